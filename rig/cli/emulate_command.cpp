// `rig emulate CONFIG.yaml [--iface NAME ...] [--lockstep|--realtime] [--cycles N] [--events FILE]
//  [--truth FILE] [--control PATH]`: the emulated hand (9 device nodes on one HandPlant) as its own process on
// SocketCAN. The configuration format and the fault commands: docs/emulator.md.
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "handrig/rig_emulate/emulate_runner.hpp"

namespace handrig::rig_cli {

void add_emulate_command(CLI::App& app, int& exit_status) {
  CLI::App* command{app.add_subcommand("emulate", "emulate the hand's 9 devices on SocketCAN (docs/emulator.md)")};
  auto options = std::make_shared<rig_emulate::EmulateOptions>();
  auto lockstep = std::make_shared<bool>(false);
  auto realtime = std::make_shared<bool>(false);
  command->add_option("config", options->config, "emulator configuration (YAML)")->required()->check(CLI::ExistingFile);
  command->add_option("--iface", options->interfaces,
                      "SocketCAN interface; once (one_bus) or three times (bus_per_finger); overrides bus.interfaces");
  auto* lock_flag = command->add_flag("--lockstep", *lockstep, "one plant step per SYNC (overrides time.mode)");
  command->add_flag("--realtime", *realtime, "the plant follows the monotonic clock (overrides time.mode)")
      ->excludes(lock_flag);
  command->add_option("--cycles", options->cycles, "stop after N SYNCs (default: run until SIGINT/SIGTERM)");
  command->add_option("--events", options->events, "write the events log (JSON lines) to FILE");
  command->add_option("--truth", options->truth,
                      "write the plant's truth, one row per SYNC, to FILE (plant.csv's columns; a new file)");
  command->add_option("--control", options->control,
                      "run-time fault commands from PATH (a FIFO), '-' for stdin (default), '' for none");
  command->callback([options, lockstep, realtime, &exit_status] {
    if (*lockstep) options->time_mode = emulator::TimeMode::lockstep;
    if (*realtime) options->time_mode = emulator::TimeMode::real_time;
    try {
      exit_status = rig_emulate::run_emulate(*options);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "rig emulate: %s\n", error.what());
      exit_status = 1;
    }
  });
}

}  // namespace handrig::rig_cli
