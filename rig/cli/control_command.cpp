// `rig control EXPERIMENT.yaml --iface NAME [--iface ...] [--lockstep|--realtime] [--cycles N]
//  [--signals FILE] [--events FILE] [--summary FILE] [--lockstep-wait-ms MS]`: the grasp controller
// against the hand on the bus (bus_hand::BusHand) as its own process on SocketCAN. The experiment format: docs/experiments.md; the controller's side:
// docs/controller.md "rig control".
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "commands.hpp"
#include "handrig/rig_control/control_runner.hpp"

namespace handrig::rig_cli {

void add_control_command(CLI::App& app, int& exit_status) {
  CLI::App* command{app.add_subcommand("control", "run the grasp controller on SocketCAN (docs/controller.md)")};
  auto options = std::make_shared<rig_control::ControlOptions>();
  auto lockstep = std::make_shared<bool>(false);
  auto realtime = std::make_shared<bool>(false);
  command->add_option("config", options->config, "manipulation experiment (YAML)")->required()->check(CLI::ExistingFile);
  command->add_option("--iface", options->interfaces,
                      "SocketCAN interface; once (one_bus) or three times (bus_per_finger); overrides bus.interfaces");
  auto* lock_flag = command->add_flag("--lockstep", *lockstep, "the controller's time is cycles x period (default)");
  command->add_flag("--realtime", *realtime, "SYNC on the monotonic clock")->excludes(lock_flag);
  command->add_option("--cycles", options->cycles, "stop after N cycles (default: at the end of the experiment)");
  command->add_option("--signals", options->signals, "write signals.csv (events.jsonl goes beside it)");
  command->add_option("--events", options->events, "the events log: must be events.jsonl beside --signals");
  command->add_option("--summary", options->summary, "write summary.json (incomplete at the start)");
  command
      ->add_option("--lockstep-wait-ms", options->lockstep_wait_ms,
                   "lockstep: how long a cycle waits for a TPDO that does not come before going on without it")
      ->check(CLI::Range(1, 60000))
      ->capture_default_str();
  // The callback holds the flags' storage: CLI11 writes into it while parsing.
  command->callback([options, lockstep, realtime, &exit_status] {
    options->lockstep = *lockstep || !*realtime;
    try {
      exit_status = rig_control::run_control(*options);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "rig control: %s\n", error.what());
      exit_status = 1;
    }
  });
}

}  // namespace handrig::rig_cli
