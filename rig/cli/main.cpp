// rig: run experiments against the emulated hand, emulate the hand, report runs.
#include "commands.hpp"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  CLI::App app{"rig: hardware-in-the-loop experiments for a multifingered hand over SocketCAN"};
  app.require_subcommand(1);
  int exit_status{0};
  handrig::rig_cli::add_emulate_command(app, exit_status);
  handrig::rig_cli::add_control_command(app, exit_status);
  handrig::rig_cli::add_run_command(app, exit_status);
  handrig::rig_cli::add_report_commands(app, exit_status);
  handrig::rig_cli::add_sweep_command(app, exit_status);
  handrig::rig_cli::add_canopen_commands(app, exit_status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int status = app.exit(error);
    // rig sdo / nmt / scan: a usage error is 2 (--help stays 0).
    if (status != 0 && argc > 1 && handrig::rig_cli::is_canopen_command(argv[1])) return 2;
    return status;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "rig: %s\n", error.what());
    return 1;
  }
  return exit_status;
}
