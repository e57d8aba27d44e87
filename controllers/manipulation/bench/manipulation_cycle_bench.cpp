// One cycle of the manipulation controller for three fingers: tactile estimate + contact
// inversion + law (53) + joint mapping (no optimizer), on the test grasp, rolling along a plan.
#include "handrig/manipulation/controller.hpp"

#include "../tests/scenario.hpp"

#include <benchmark/benchmark.h>

namespace {

void BM_ManipulationCycle_ThreeFingers(benchmark::State& state) {
  handrig::manipulation::test::Scenario s{};
  s.input.object_reference.twist_body_o(2) = 0.01;
  for (auto& f : s.input.fingers) f.plan.alpha_o_dot = handrig::manipulation::Vec2{0.0, 0.01};
  const handrig::manipulation::ManipulationModel m{make_manipulation_model(s.hand, handrig::manipulation::ManipulationConfig{})};
  handrig::manipulation::ManipulationWorkspace ws{make_workspace(m, s.q)};
  handrig::manipulation::CycleOutput out{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(step(m, ws, s.input, out));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ManipulationCycle_ThreeFingers);

}  // namespace

BENCHMARK_MAIN();
