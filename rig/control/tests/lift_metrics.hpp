#pragma once
// The paper's measures of a run on the bus: force tracking error |x_i^d - x_i| (x_i from the F/T
// sensors, the cycles whose reading the controller used) and the object's position error
// |p^d - p| with p the emulator's plant truth, both after the first 0.5 s of controller time.

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "virtual_bus_rig.hpp"

namespace handrig::rig_control::testing {

struct LiftMetrics {
  double force_max_n{0.0};
  double position_max_mm{0.0};
  long cycles{0};
  long measured_cycles{0};
  int bring_up_cycles{-1};
  double final_height_m{0.0};
  grasp_controller::Phase final_phase{grasp_controller::Phase::bring_up};
  double fault_at_s{-1.0};
  double height_at_fault_m{0.0};

  /// One cycle's record against the plant's truth.
  void add(const grasp_controller::CycleRecord& rec, const hand_plant::HandState& truth, bool stepped) {
    ++cycles;
    if (!stepped) return;
    final_phase = rec.decision.phase;
    if (bring_up_cycles < 0 && rec.decision.phase != grasp_controller::Phase::bring_up) bring_up_cycles = static_cast<int>(cycles);
    final_height_m = truth.object.position_m.z();
    if (rec.decision.phase == grasp_controller::Phase::fault && fault_at_s < 0.0) {
      fault_at_s = rec.time_s;
      height_at_fault_m = truth.object.position_m.z();
    }
    if (rec.time_s < 0.5 || rec.decision.phase == grasp_controller::Phase::fault) return;
    ++measured_cycles;
    for (std::size_t i = 0; i < grasp_controller::kFingers; ++i) {
      if (!rec.force_reading_used[i]) continue;
      const kinematics::Vec3 d{rec.x_desired[i].head<3>()};
      const kinematics::Vec3 m{rec.x_measured[i].head<3>()};
      force_max_n = std::max(force_max_n, (d - m).norm());
    }
    const kinematics::Vec3 p{truth.object.position_m};
    const kinematics::Vec3 p_d{rec.object_desired_w.translation};
    position_max_mm = std::max(position_max_mm, (p - p_d).norm() * 1e3);
  }

  void print(const char* what) const {
    std::printf("%s: %ld cycles (bring-up %d), force error max %.3f N, object error max %.3f mm, z %.4f m, phase %s\n",
                what, cycles, bring_up_cycles, force_max_n, position_max_mm, final_height_m,
                grasp_controller::to_string(final_phase));
  }
};

/// Runs until the loop's end rule ends the run (rig_loop::EndRule, configured from the
/// experiment as `rig control` configures it): the controller releases or is done, the fault has
/// been shown for run.run_on_after_fault_s, or run.max_duration_s of controller time; or the
/// controller has not stepped after 100 cycles. `each` sees every cycle.
template <typename Each>
LiftMetrics run(VirtualBusRig& hand, Each&& each) {
  LiftMetrics m{};
  for (;;) {
    const bool more = hand.cycle();
    const bool stepped = hand.stepped();
    m.add(hand.record(), hand.emulator->state(), stepped);
    each(hand.record(), stepped);
    if (!more || (!stepped && m.cycles > 100)) break;
  }
  return m;
}

}  // namespace handrig::rig_control::testing
