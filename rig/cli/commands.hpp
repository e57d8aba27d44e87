#pragma once
// The subcommands of `rig`. Each adds itself to the app; its callback runs the command and stores
// the process exit status in `exit_status` (0 success, 1 the command failed, 2 bad usage).

#include <CLI/CLI.hpp>

#include <string_view>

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
/// `rig sdo`, `rig nmt`, `rig scan`: the CANopen tools (rig/canopen_tools).
void add_canopen_commands(CLI::App& app, int& exit_status);
/// True for the names add_canopen_commands adds: their usage errors exit 2 (CLI11's own codes
/// are 100 and above), as their documentation says.
bool is_canopen_command(std::string_view name) noexcept;

}  // namespace handrig::rig_cli
