// The controller's compute per cycle over the paper's lift on the in-process bus, in lockstep:
// ControllerNode::compute, i.e. the proxies' readings into ControllerInputs, GraspController::step
// (state estimation, the optimizer warm-started, law (53), joint mapping) and the set-points into
// the proxies; the bus, the emulator and the plant are outside the timed span. Prints median,
// p99 and max over every cycle the controller ran, and the optimizer's share (its solve time).
// Not a test: its figures describe the machine (docs/controller.md "Compute per cycle").
//
//   controller_cycle_bench [EXPERIMENT.yaml]

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <vector>

#include "virtual_bus_rig.hpp"
#include "handrig/rig_control/control_config.hpp"

namespace {

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(p / 100.0 * static_cast<double>(v.size()))));
  return v[rank - 1];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace handrig;
  const rig_control::testing::ResolvedExperiment x =
      rig_control::testing::load_experiment(argc > 1 ? argv[1] : HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml");
  const rig_control::ControlConfig& config = x.control;
  rig_control::testing::VirtualBusRig hand{config, x.emulator};
  std::vector<double> compute_us;
  std::vector<double> solve_us;
  compute_us.reserve(20000);
  solve_us.reserve(20000);
  for (;;) {
    const bool more = hand.cycle();
    if (!hand.stepped()) {
      if (!more) break;
      continue;
    }
    // The loop's own measure: GraspController::step and BusHand::write (set-points to RPDOs).
    compute_us.push_back(hand.loop->last_compute_us());
    const grasp_controller::CycleRecord& rec = hand.record();
    if (rec.solved_this_cycle) solve_us.push_back(rec.solve_time_us);
    const grasp_controller::Phase phase = rec.decision.phase;
    if (!more || phase == grasp_controller::Phase::releasing || phase == grasp_controller::Phase::done || phase == grasp_controller::Phase::fault)
      break;
  }
  std::printf("controller compute per cycle (rig_loop::ControlLoop: GraspController::step + BusHand::write),\n"
              "%s on the in-process bus, lockstep, %zu cycles:\n",
              config.experiment.c_str(), compute_us.size());
  std::printf("  compute: median %.2f us, p99 %.2f us, max %.2f us\n", percentile(compute_us, 50),
              percentile(compute_us, 99), *std::max_element(compute_us.begin(), compute_us.end()));
  std::printf("  of which the optimizer's solve: median %.2f us, p99 %.2f us, max %.2f us (%zu solves)\n",
              percentile(solve_us, 50), percentile(solve_us, 99), *std::max_element(solve_us.begin(), solve_us.end()),
              solve_us.size());
  std::printf("  final phase %s\n", grasp_controller::to_string(hand.record().decision.phase));
  return 0;
}
