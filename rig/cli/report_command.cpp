// `rig report RUN_DIR|CAMPAIGN_DIR [--out DIR]` and `rig compare RUN... [--out FILE]`: thin C++ front
// ends to the scripts in rig/report (matplotlib lives in Debian's /usr/bin/python3). The scripts
// are found at $HANDRIG_REPORT_SCRIPTS if set, else at the source path compiled in by CMake,
// else at ../share/handrig/report next to the executable (an installed layout).
#include "commands.hpp"
#include "python_script.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef HANDRIG_REPORT_SCRIPTS
#error "HANDRIG_REPORT_SCRIPTS must name rig/report"
#endif

namespace handrig::rig_cli {

namespace {

// The scripts answer 0 or 1; a signal that ended one is a failure of the command.
int run_script(const std::string& script, const std::vector<std::string>& arguments) {
  const int status = run_python_script(
      PythonScript{.folder = "report", .source_path = HANDRIG_REPORT_SCRIPTS, .environment = "HANDRIG_REPORT_SCRIPTS",
                   .script = script},
      arguments);
  return status == 0 ? 0 : 1;
}

}  // namespace

void add_report_commands(CLI::App& app, int& exit_status) {
  // CLI11 binds options to storage that must outlive parsing; one subcommand per process.
  struct Options {
    std::string run{};
    std::string out{};
    std::vector<std::string> runs{};
    std::string compare_out{};
  };
  static Options options;

  CLI::App* report{
      app.add_subcommand("report", "the paper's figures (PNG) and report.md from a run directory, or a campaign's maps")};
  report->add_option("run", options.run, "the run directory, or a campaign directory (rig sweep)")->required();
  report->add_option("--out", options.out, "where to write them (default RUN/report)");
  report->callback([&exit_status] {
    try {
      // What is and is not a run directory (a missing or damaged summary, one killed as it
      // started) is judged in one place, the scripts' runlib.load_summary.
      std::vector<std::string> arguments{options.run};
      if (!options.out.empty()) arguments.insert(arguments.end(), {"--out", options.out});
      exit_status = run_script("report.py", arguments);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "rig report: %s\n", error.what());
      exit_status = 1;
    }
  });

  CLI::App* compare{app.add_subcommand(
      "compare", "runs' metrics side by side (Markdown on stdout): two runs with their difference, or more, or a campaign")};
  compare->add_option("runs", options.runs, "run directories (two or more), or a campaign directory (rig sweep)")
      ->required();
  compare->add_option("--out", options.compare_out, "also write the table to this file");
  compare->callback([&exit_status] {
    try {
      std::vector<std::string> arguments = options.runs;
      if (!options.compare_out.empty()) arguments.insert(arguments.end(), {"--out", options.compare_out});
      exit_status = run_script("compare.py", arguments);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "rig compare: %s\n", error.what());
      exit_status = 1;
    }
  });
}

}  // namespace handrig::rig_cli
