#pragma once
// The subcommands of `rig`. Each adds itself to the app; its callback runs the command and stores
// the process exit status in `exit_status` (0 success, 1 the command failed, 2 bad usage).

#include <CLI/CLI.hpp>

namespace handrig::rig_cli {

void add_emulate_command(CLI::App& app, int& exit_status);
/// `rig control`: the grasp controller on the bus.
void add_control_command(CLI::App& app, int& exit_status);
/// `rig run`.
void add_run_command(CLI::App& app, int& exit_status);
/// `rig report` and `rig compare`.
void add_report_commands(CLI::App& app, int& exit_status);
/// `rig sweep`.
void add_sweep_command(CLI::App& app, int& exit_status);

}  // namespace handrig::rig_cli
