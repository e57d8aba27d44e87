// `rig emulate` and `rig control` as two separate processes on a real SocketCAN bus (vcan,
// natively or under User-Mode Linux), in lockstep: the controller sends SYNC, waits on the bus
// for each SYNC's TPDOs, runs the grasp controller and sends the set-points; the emulator steps
// its plant once per SYNC. The paper's first experiment (about 80 s under UML, ~130 SYNCs/s):
// bring-up, the grasp settled for 0.5 s, 100 mm along z in 10 s, then the release ends the run.
// Checks that the controller completes bring-up and grasps (events.jsonl), ends the experiment
// (exit status 0, summary.json completed) and that signals.csv shows the paper's limits after the
// first 0.5 s (Sec. VIII): force tracking error < 1.0 N, object error < 1.0 mm (the controller's
// estimate of the object: the plant's truth lives in the emulator's process).

#include <fcntl.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "vcan_test_support.hpp"

namespace handrig::vcan_test {
namespace {

using namespace std::chrono_literals;
using can::vcan_test::bus_interface;
using can::vcan_test::wait_exit_status;

constexpr double kDeg = std::numbers::pi / 180.0;

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in{path};
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int null_fd = ::open("/dev/null", O_RDONLY);
  if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(HANDRIG_RIG_EXE, argv.data());
  std::perror("execv rig");
  ::_exit(127);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s{line};
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  return out;
}

TEST(ControlOnVcan, PaperLiftAsTwoProcesses_WithinThePapersLimits) {
  const std::string iface = bus_interface();
  ASSERT_FALSE(iface.empty());
  const auto dir = std::filesystem::temp_directory_path() / "handrig_vcan_control";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "run");

  // The experiment: the paper's first (100 mm along z in 10 s) from 0.40 m; the emulator placed to match
  // (each contact at the finger nearest in longitude: 151.8, 34.5, -94.5 degrees).
  const auto experiment = dir / "vcan-lift.yaml";
  {
    std::ofstream out{experiment};
    out << "experiment: vcan-lift\nkind: manipulation\n"
        << "grasp: {object_center_m: [0, 0, 0.40], contacts_deg: [[0, 151.8], [0, -94.5], [0, 34.5]]}\n"
        << "controller:\n  phases: {grasp_settle_s: 0.5, motion_duration_s: 10.0, hold_s: 0.0, release_s: 0.1}\n"
        << "  motion: {twist: [0, 0, 1, 0, 0, 0], amount: 0.100}\n"
        << "bus: {layout: one_bus}\n";
  }
  const auto emulate = dir / "emulate.yaml";
  {
    std::ofstream out{emulate};
    out << "time: {mode: lockstep, sync_period_s: 0.001}\n"
        << "bus: {layout: one_bus, interfaces: [" << iface << "]}\n"
        << "object: {position_m: [0.0, 0.0, 0.40]}\n"
        << "grasp:\n  depth_m: 0.0005\n  sites:\n"
        << "    - {longitude_rad: " << 151.8 * kDeg << ", latitude_rad: 0.0}\n"
        << "    - {longitude_rad: " << 34.5 * kDeg << ", latitude_rad: 0.0}\n"
        << "    - {longitude_rad: " << -94.5 * kDeg << ", latitude_rad: 0.0}\n";
  }
  const auto run = dir / "run";
  // The controller first: it resets the devices (NMT) and waits for their boot-up, so the order
  // in which the two processes come up does not matter.
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t control = spawn({"rig", "control", experiment.string(), "--iface", iface, "--lockstep", "--signals",
                               (run / "signals.csv").string(), "--summary", (run / "summary.json").string(),
                               "--cycles", "12000"});
  ASSERT_GT(control, 0);
  const pid_t emulator =
      spawn({"rig", "emulate", emulate.string(), "--iface", iface, "--lockstep", "--control", ""});
  ASSERT_GT(emulator, 0);
  int raw_status = 0;
  const pid_t reaped = ::waitpid(control, &raw_status, 0);
  const int control_status = reaped == control && WIFEXITED(raw_status) ? WEXITSTATUS(raw_status) : -1;
  if (control_status < 0) std::printf("rig control: waitpid %d, raw status 0x%x\n", static_cast<int>(reaped), raw_status);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::kill(emulator, SIGTERM);
  EXPECT_EQ(wait_exit_status(emulator), 0);
  EXPECT_EQ(control_status, 0) << "rig control did not complete the experiment";

  const std::string summary = slurp(run / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos) << summary;
  const std::string events = slurp(run / "events.jsonl");
  EXPECT_NE(events.find("bring_up -> grasping"), std::string::npos) << events;
  EXPECT_NE(events.find("grasping -> manipulating"), std::string::npos) << events;
  EXPECT_NE(events.find("manipulating -> holding"), std::string::npos) << events;
  EXPECT_EQ(events.find("\"kind\":\"fault\""), std::string::npos) << events;

  std::ifstream csv{run / "signals.csv"};
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const std::vector<std::string> header = split(line);
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return std::size_t{0};
  };
  const std::size_t time = column("time_s");
  std::vector<std::size_t> desired, measured, object_desired, object_actual;
  for (const char* axis : {"x", "y", "z"}) {
    object_desired.push_back(column(std::string{"object_desired_"} + axis + "_m"));
    object_actual.push_back(column(std::string{"object_actual_"} + axis + "_m"));
  }
  for (int f = 1; f <= 3; ++f) {
    for (const char* axis : {"x", "y", "z"}) {
      desired.push_back(column("finger" + std::to_string(f) + "_force_desired_" + axis + "_n"));
      measured.push_back(column("finger" + std::to_string(f) + "_force_" + axis + "_n"));
    }
  }
  double worst = 0.0;
  double worst_object_mm = 0.0;
  long rows = 0, measured_rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> cells = split(line);
    ASSERT_EQ(cells.size(), header.size());
    ++rows;
    if (std::strtod(cells[time].c_str(), nullptr) < 0.5) continue;
    // On the bus the controller knows the object only by its estimate (from the fingers'
    // kinematics and the contacts); the plant's truth stays in the emulator's process.
    double object_sq = 0.0;
    for (std::size_t a = 0; a < 3; ++a) {
      const double d = std::strtod(cells[object_desired[a]].c_str(), nullptr);
      const double m = std::strtod(cells[object_actual[a]].c_str(), nullptr);
      object_sq += (d - m) * (d - m);
    }
    worst_object_mm = std::max(worst_object_mm, 1e3 * std::sqrt(object_sq));
    for (std::size_t finger = 0; finger < 3; ++finger) {
      double sq = 0.0;
      bool any_nan = false;
      for (std::size_t a = 0; a < 3; ++a) {
        const double d = std::strtod(cells[desired[3 * finger + a]].c_str(), nullptr);
        const double m = std::strtod(cells[measured[3 * finger + a]].c_str(), nullptr);
        any_nan = any_nan || std::isnan(m);
        sq += (d - m) * (d - m);
      }
      if (any_nan) continue;  // a reading the controller did not use
      worst = std::max(worst, std::sqrt(sq));
      ++measured_rows;
    }
  }
  // Bring-up (4 cycles) + 0.5 s grasp + 10 s motion, then one cycle of holding: the release ends it.
  EXPECT_EQ(rows, 10505);
  EXPECT_GT(measured_rows, 3 * 9950);
  // The paper's limits (Sec. VIII): contact-force tracking error < 1.0 N, object error < 1.0 mm.
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(worst_object_mm, 1.0);
  std::printf("rig control + rig emulate over %s (%s): %ld cycles in %.1f s (%.0f cycles/s), force error max %.3f N "
              "over %ld finger-cycles, object error (estimate) max %.3f mm\n",
              iface.c_str(), std::getenv("HANDRIG_VCAN_VIA") != nullptr ? std::getenv("HANDRIG_VCAN_VIA") : "?", rows,
              seconds, static_cast<double>(rows) / seconds, worst, measured_rows, worst_object_mm);
  std::printf("summary.json:\n%s\n", summary.c_str());
}

}  // namespace
}  // namespace handrig::vcan_test
