// `rig sweep CAMPAIGN.yaml [--scheduler ADDRESS] [--workers N] [--out DIR] [--resume] [--yes] [--check]`:
// a campaign's runs as tasks on Dask distributed (docs/campaigns.md). A thin front end to
// rig/sweep/sweep.py (Dask lives in Debian's /usr/bin/python3), which runs this executable's
// `rig run` for every task.
#include "commands.hpp"
#include "python_script.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef HANDRIG_SWEEP_SCRIPTS
#error "HANDRIG_SWEEP_SCRIPTS must name rig/sweep"
#endif

namespace handrig::rig_cli {

void add_sweep_command(CLI::App& app, int& exit_status) {
  // CLI11 binds options to storage that must outlive parsing; one subcommand per process.
  struct Options {
    std::string campaign{};
    std::string scheduler{};
    int workers{0};
    std::string out{};
    bool resume{false};
    bool yes{false};
    bool no_progress{false};
    bool check{false};
  };
  static Options options;
  CLI::App* sweep{app.add_subcommand("sweep", "a campaign of runs (YAML: a base experiment and its axes) on Dask")};
  sweep->add_option("campaign", options.campaign, "the campaign file (rig/campaigns/*.yaml)")->required();
  CLI::Option* scheduler = sweep->add_option(
      "--scheduler", options.scheduler,
      "a running Dask scheduler (tcp://HOST:PORT); default: a local cluster of one worker per core");
  sweep->add_option("--workers", options.workers, "the local cluster's workers (default: one per core)")
      ->check(CLI::Range(1, 1024))
      ->excludes(scheduler);
  sweep->add_option("--out", options.out, "the campaign directory (default campaigns/<campaign>)");
  sweep->add_flag("--resume", options.resume,
                  "finish the campaign in --out: runs already finished there (same resolved configuration) are kept");
  sweep->add_flag("--yes", options.yes, "run a campaign of more than 1000 runs");
  sweep->add_flag("--no-progress", options.no_progress, "no progress line on stderr");
  sweep->add_flag("--check", options.check,
                  "read and expand the campaign, check and resolve every run (rig run --check), and exit: no cluster, "
                  "no campaign directory");
  sweep->callback([&exit_status] {
    try {
      std::vector<std::string> arguments{options.campaign};
      if (!options.scheduler.empty()) arguments.insert(arguments.end(), {"--scheduler", options.scheduler});
      if (options.workers > 0) arguments.insert(arguments.end(), {"--workers", std::to_string(options.workers)});
      if (!options.out.empty()) arguments.insert(arguments.end(), {"--out", options.out});
      if (options.resume) arguments.emplace_back("--resume");
      if (options.yes) arguments.emplace_back("--yes");
      if (options.no_progress) arguments.emplace_back("--no-progress");
      if (options.check) arguments.emplace_back("--check");
      arguments.insert(arguments.end(), {"--rig", std::filesystem::read_symlink("/proc/self/exe").string()});
      exit_status = run_python_script(PythonScript{.folder = "sweep", .source_path = HANDRIG_SWEEP_SCRIPTS,
                                                   .environment = "HANDRIG_SWEEP_SCRIPTS", .script = "sweep.py"},
                                      arguments);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "rig sweep: %s\n", error.what());
      exit_status = 1;
    }
  });
}

}  // namespace handrig::rig_cli
