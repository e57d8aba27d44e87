// Placeholder until this subcommand is written: it refuses clearly instead of pretending.
#include "commands.hpp"

#include <cstdio>

namespace handrig::rig_cli {

void add_report_commands(CLI::App& app, int& exit_status) {
  CLI::App* command{app.add_subcommand("report", "not built yet")};
  command->allow_extras();
  command->callback([&exit_status] {
    std::fprintf(stderr, "rig report: not built yet\n");
    exit_status = 2;
  });
}

}  // namespace handrig::rig_cli
