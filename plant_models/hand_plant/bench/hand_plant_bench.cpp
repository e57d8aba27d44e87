// The cost of the three-finger plant step (CVODE servos + ODE contact + F/T + tactile) in the
// paper's grasp; prints the real-time factor. Run: hand_plant_bench [--benchmark_repetitions=N].
#include "handrig/hand_plant/hand_plant.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace handrig::hand_plant;

enum class Servo { configured, adams_zero_order_hold, bdf_zero_order_hold };

void run_grasp(benchmark::State& state, bool tactile, int substeps, Servo servo = Servo::configured) {
  HandPlantConfig config{};
  config.sample_tactile = tactile;
  config.world.substeps = substeps;
  if (servo != Servo::configured) config.integrator.input_hold = InputHold::zero_order;
  if (servo == Servo::bdf_zero_order_hold) config.integrator.method = ServoMethod::bdf_newton_dense;
  HandPlant plant{config};
  RigidBodyState object{};
  object.position_m = handrig::kinematics::Vec3{0.0, 0.0, 0.56};
  const auto& a{config.geometry.base_angles_rad};
  const auto q0{solve_grasp(plant.model(), object.position_m, config.world.object_radius_m,
                            config.world.fingertip_radius_m,
                            {ContactSite{a[0], 0.0}, ContactSite{a[1], 0.0}, ContactSite{a[2], 0.0}}, 5e-4)};
  constexpr int kSteps{10000};  // 10 s at the 1 ms SYNC
  for (auto _ : state) {
    plant.reset(object, q0);
    for (int k{0}; k < kSteps; ++k) {
      auto q{q0};
      q[1](1) += 0.002 * std::sin(2.0 * M_PI * 0.5 * k * 1e-3);  // a slowly moving finger
      benchmark::DoNotOptimize(plant.step(1e-3, hold(q)));
    }
    benchmark::DoNotOptimize(plant.state().object.position_m.z());
  }
  state.counters["sim_s_per_iter"] = 10.0;
  // Seconds per (1e6 steps), i.e. microseconds per step.
  state.counters["step_us"] = benchmark::Counter(static_cast<double>(state.iterations()) * kSteps * 1e-6,
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["realtime_factor"] = benchmark::Counter(static_cast<double>(state.iterations()) * 10.0,
                                                         benchmark::Counter::kIsRate);
}

void BM_HandPlant10s_WithTactile(benchmark::State& s) { run_grasp(s, true, 1); }
void BM_HandPlant10s_NoTactile(benchmark::State& s) { run_grasp(s, false, 1); }
void BM_HandPlant10s_WithTactile_4Substeps(benchmark::State& s) { run_grasp(s, true, 4); }
void BM_HandPlant10s_WithTactile_AdamsZeroOrderHold(benchmark::State& s) {
  run_grasp(s, true, 1, Servo::adams_zero_order_hold);
}
void BM_HandPlant10s_WithTactile_BdfZeroOrderHold(benchmark::State& s) {
  run_grasp(s, true, 1, Servo::bdf_zero_order_hold);
}

BENCHMARK(BM_HandPlant10s_WithTactile)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HandPlant10s_NoTactile)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HandPlant10s_WithTactile_4Substeps)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HandPlant10s_WithTactile_AdamsZeroOrderHold)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HandPlant10s_WithTactile_BdfZeroOrderHold)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
