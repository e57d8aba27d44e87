// hand_emulator_bench: the emulated hand in lockstep on the in-process bus, with BusMaster and
// the 9 proxies as controller holding the grasp: how long 10 s of simulated time (10,000 SYNCs
// of 1 ms, after bring-up) take on this machine. Not a test: its figures describe the machine.
//
//   hand_emulator_bench [SYNCS] [REPETITIONS]        defaults 10000 and 3
//
// Prints each repetition's wall time, per-SYNC time and real-time factor, and their median.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "emulated_hand.hpp"

namespace {

using handrig::emulator::testing::EmulatedHand;

struct Run {
  double wall_s{0.0};
  double object_drift_m{0.0};
  bool all_operational{false};
};

Run run_once(int syncs) {
  EmulatedHand hand;
  hand.power_on();
  if (hand.bring_up() != 4) {
    std::fprintf(stderr, "bring-up failed\n");
    std::exit(1);
  }
  const auto start_position = hand.emulator->state().object.position_m;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < syncs; ++k) hand.cycle_holding();
  const auto t1 = std::chrono::steady_clock::now();
  Run r{};
  r.wall_s = std::chrono::duration<double>(t1 - t0).count();
  r.object_drift_m = (hand.emulator->state().object.position_m - start_position).norm();
  r.all_operational = hand.master->all_in(handrig::nodes::DeviceState::operational);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int syncs = argc > 1 ? std::atoi(argv[1]) : 10'000;
  const int repetitions = argc > 2 ? std::atoi(argv[2]) : 3;
  if (syncs <= 0 || repetitions <= 0) {
    std::fprintf(stderr, "usage: hand_emulator_bench [SYNCS] [REPETITIONS]\n");
    return 2;
  }
  const double simulated_s = syncs * 1e-3;
  std::printf("lockstep, in-process bus, master + 9 proxies + emulator (ODE + CVODE + F/T + tactile),\n"
              "grasp held, %d SYNCs = %.1f s simulated per repetition\n",
              syncs, simulated_s);
  std::vector<double> walls;
  for (int i = 0; i < repetitions; ++i) {
    const Run r = run_once(syncs);
    walls.push_back(r.wall_s);
    std::printf("  repetition %d: %.1f ms wall, %.2f us per SYNC, %.1fx real time; object drift %.2e m; %s\n", i + 1,
                r.wall_s * 1e3, r.wall_s / syncs * 1e6, simulated_s / r.wall_s, r.object_drift_m,
                r.all_operational ? "all 9 devices operational" : "NOT all operational");
  }
  std::sort(walls.begin(), walls.end());
  const double median = walls[walls.size() / 2];
  std::printf("median: %.1f ms for %.1f s simulated = %.1fx real time (target: 20x, under %.0f ms)\n", median * 1e3,
              simulated_s, simulated_s / median, simulated_s / 20.0 * 1e3);
  return 0;
}
