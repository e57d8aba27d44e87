// handrig-eds OUTDIR: writes the CiA 306 EDS file of each device type (joint_controller.eds,
// force_torque_sensor.eds, tactile_array.eds) from its object dictionary into OUTDIR.
// handrig-eds --check DIR: compares DIR's files with what would be written; exit status 1 and
// the first differing line of each stale or missing file (the ctest canopen_eds_up_to_date runs
// it on docs/eds, so a dictionary change without regenerated EDS files fails the suite).
// Exit status: 0 done / up to date, 1 stale or an I/O error, CLI11's usage status for bad arguments.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "handrig/canopen/eds.hpp"

namespace {

using handrig::canopen::DeviceProfile;

/// The date of the dictionary's present revision: bump FileVersion and the dates when the
/// dictionaries change (the files must not depend on the day they are generated).
handrig::canopen::EdsFileInfo file_info(DeviceProfile profile) {
  handrig::canopen::EdsFileInfo info;
  info.file_name = handrig::canopen::eds_file_name(profile);
  info.file_version = 1;
  info.file_revision = 0;
  info.creation_date = "12-22-2026";
  info.creation_time = "12:00PM";
  info.modification_date = "12-22-2026";
  info.modification_time = "12:00PM";
  return info;
}

/// 1-based number of the first line where a and b differ (0 if equal).
std::size_t first_difference(const std::string& a, const std::string& b) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < a.size() || i < b.size(); ++i) {
    if (i >= a.size() || i >= b.size() || a[i] != b[i]) return line;
    if (a[i] == '\n') ++line;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes the CiA 306 EDS files of the hand's device types from their object dictionaries"};
  std::string directory;
  bool check = false;
  app.add_option("directory", directory, "where the .eds files are written (or checked)")->required();
  app.add_flag("--check", check, "compare the files in DIRECTORY with the dictionaries instead of writing");
  CLI11_PARSE(app, argc, argv);

  int status = 0;
  for (const DeviceProfile profile :
       {DeviceProfile::joint_controller, DeviceProfile::force_torque_sensor, DeviceProfile::tactile_array}) {
    const handrig::canopen::EdsFileInfo info = file_info(profile);
    const std::string text = handrig::canopen::write_eds(handrig::canopen::device_dictionary(profile), info);
    const std::filesystem::path path = std::filesystem::path{directory} / info.file_name;
    if (check) {
      std::ifstream in{path, std::ios::binary};
      if (!in) {
        fmt::print(stderr, "handrig-eds: {} is missing: run handrig-eds {}\n", path.string(), directory);
        status = 1;
        continue;
      }
      std::stringstream existing;
      existing << in.rdbuf();
      if (const std::size_t line = first_difference(existing.str(), text); line != 0) {
        fmt::print(stderr, "handrig-eds: {} is stale (differs from the dictionary at line {}): run handrig-eds {}\n",
                   path.string(), line, directory);
        status = 1;
      } else {
        fmt::print("{}: up to date\n", path.string());
      }
      continue;
    }
    std::ofstream out{path, std::ios::binary | std::ios::trunc};
    out << text;
    out.close();
    if (!out) {
      fmt::print(stderr, "handrig-eds: cannot write {}\n", path.string());
      return 1;
    }
    fmt::print("{}: {} bytes\n", path.string(), text.size());
  }
  return status;
}
