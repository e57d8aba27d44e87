// The emulator's remaining fault kinds (docs/emulator.md "Faults"), each injected once mid-lift on
// one device, with the reaction docs/controller.md documents ("Reactions to bad conditions", "On
// the bus"): late frames of an F/T sensor and of a joint controller, duplicated frames, corrupted
// frames (wrong length, garbage payload), a babbling idiot at a lower id, an F/T sensor saturated,
// stuck and biased, a joint that stops following its set-point. Expected values: the paper's
// limits (force error < 1 N, object error < 1 mm), the documented reactions and the injected
// magnitudes. The controller sees only the bus; the plant's truth is the emulator's.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "handrig/rig_control/control_config.hpp"
#include "lift_metrics.hpp"

namespace handrig::rig_control::testing {
namespace {

ResolvedExperiment paper_lift() { return load_experiment(HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml"); }

constexpr double kInjectAtS = 5.0;  // mid-lift: the object moves up at ~10 mm/s

emulator::FaultSpec fault(emulator::DeviceKind kind, std::uint8_t finger, emulator::FaultKind what,
                          std::uint64_t duration_cycles) {
  emulator::FaultSpec spec{};
  spec.device = {.kind = kind, .finger = finger};
  spec.kind = what;
  spec.duration_cycles = duration_cycles;
  return spec;
}

/// What the controller did with finger f's readings while the fault was active (from the cycle
/// it was injected for duration cycles).
struct Window {
  long cycles{0};
  long wrench_not_fresh{0};
  long joints_not_fresh{0};
  long saturated{0};
  long force_used{0};
  long used_not_fresh{0};       ///< an F/T reading used that did not answer this SYNC
  long used_saturated{0};       ///< a saturated F/T reading used
  long commanded_stale{0};      ///< the finger commanded on joint feedback that was not fresh
  long not_commanded{0};
};

struct Outcome {
  LiftMetrics m{};
  Window w{};
  double trajectory_at_fault{-1.0};
  std::uint64_t unused_before{0};
  std::uint64_t stale_before{0};
  /// Force error |x^d - x| (readings used) over all fingers: before the injection (after the first
  /// 0.5 s), from it to 100 cycles after the window, and after that.
  double force_before_n{0.0};
  double force_during_n{0.0};
  double force_after_n{0.0};
  long cycles_after_window{0};
};

/// The paper's lift with `spec` injected at kInjectAtS on finger f's device; `each` sees the cycles
/// of the fault's window (spec.duration_cycles, or the rest of the run if 0).
template <typename Each>
Outcome lift_with(VirtualBusRig& hand, std::size_t f, const emulator::FaultSpec& spec, Each&& each) {
  Outcome o{};
  bool injected = false;
  long window_left = -1;
  o.m = run(hand, [&](const grasp_controller::CycleRecord& rec, bool stepped) {
    if (!stepped) return;
    if (!injected && rec.time_s >= kInjectAtS) {
      o.unused_before = hand.controller.counters().unused_force_readings;
      o.stale_before = hand.controller.counters().stale_joint_cycles;
      ASSERT_TRUE(hand.emulator->inject(spec, hand.now));
      injected = true;
      window_left = spec.duration_cycles == 0 ? -2 : static_cast<long>(spec.duration_cycles) + 1;
      return;
    }
    if (rec.decision.phase == grasp_controller::Phase::fault && o.trajectory_at_fault < 0.0)
      o.trajectory_at_fault = rec.decision.trajectory_time_s;
    const grasp_controller::FingerReadings& r = hand.inputs().fingers[f];
    if (window_left == 0) ++o.cycles_after_window;
    if (rec.time_s >= 0.5 && rec.decision.phase != grasp_controller::Phase::fault) {
      double& slot = !injected ? o.force_before_n : (o.cycles_after_window > 100 ? o.force_after_n : o.force_during_n);
      for (std::size_t i = 0; i < grasp_controller::kFingers; ++i) {
        if (!rec.force_reading_used[i]) continue;
        const kinematics::Vec3 d{rec.x_desired[i].head<3>()};
        const kinematics::Vec3 m{rec.x_measured[i].head<3>()};
        slot = std::max(slot, (d - m).norm());
      }
    }
    if (window_left != -1 && window_left != 0) {
      if (window_left > 0) --window_left;
      ++o.w.cycles;
      if (!r.wrench_fresh) ++o.w.wrench_not_fresh;
      if (!r.joints_fresh) ++o.w.joints_not_fresh;
      if (r.wrench_saturated) ++o.w.saturated;
      if (rec.force_reading_used[f]) ++o.w.force_used;
      if (!rec.commands[f].send) ++o.w.not_commanded;
      each(rec, r);
    }
    // Over the whole run: never a stale or saturated F/T reading used, never a command on stale joints.
    if (rec.force_reading_used[f] && !r.wrench_fresh) ++o.w.used_not_fresh;
    if (rec.force_reading_used[f] && r.wrench_saturated) ++o.w.used_saturated;
    if (rec.commands[f].send && !r.joints_fresh) ++o.w.commanded_stale;
  });
  return o;
}

Outcome lift_with(VirtualBusRig& hand, std::size_t f, const emulator::FaultSpec& spec) {
  return lift_with(hand, f, spec, [](const grasp_controller::CycleRecord&, const grasp_controller::FingerReadings&) {});
}

void print(const char* what, const Outcome& o, const VirtualBusRig& hand) {
  o.m.print(what);
  const grasp_controller::ControllerCounters& c = hand.controller.counters();
  const bus_hand::BusHandCounters& n = hand.bus->counters();
  std::printf("  window %ld cycles: wrench not fresh %ld, joints not fresh %ld, saturated %ld, force used %ld, "
              "not commanded %ld; run: used stale %ld, used saturated %ld, commanded stale %ld\n",
              o.w.cycles, o.w.wrench_not_fresh, o.w.joints_not_fresh, o.w.saturated, o.w.force_used,
              o.w.not_commanded, o.w.used_not_fresh, o.w.used_saturated, o.w.commanded_stale);
  std::printf("  controller: unused force %llu (before %llu), stale joint cycles %llu (before %llu); node: incomplete %llu, "
              "held set-points %llu; fault at %.3f s\n",
              static_cast<unsigned long long>(c.unused_force_readings), static_cast<unsigned long long>(o.unused_before),
              static_cast<unsigned long long>(c.stale_joint_cycles), static_cast<unsigned long long>(o.stale_before),
              static_cast<unsigned long long>(n.incomplete_cycles), static_cast<unsigned long long>(n.held_setpoints),
              o.m.fault_at_s);
  std::printf("  force error max: before %.3f N, during (to 100 cycles after the window) %.3f N, after %.3f N\n",
              o.force_before_n, o.force_during_n, o.force_after_n);
  for (std::size_t f = 0; f < grasp_controller::kFingers; ++f) {
    const bus_hand::FingerProxies& p = hand.bus->finger(f);
    for (const nodes::DeviceProxy* d : {static_cast<const nodes::DeviceProxy*>(p.joint.get()),
                                        static_cast<const nodes::DeviceProxy*>(p.force_torque.get())}) {
      const nodes::ProxyCounters& k = d->counters();
      std::printf("  finger %zu node 0x%02x %s: late %llu dup %llu malformed %llu ambiguous %llu stale %llu "
                  "no data %llu emcy %llu\n",
                  f, static_cast<unsigned>(d->node().value), nodes::to_string(d->state()),
                  static_cast<unsigned long long>(k.late_frames), static_cast<unsigned long long>(k.duplicate_frames),
                  static_cast<unsigned long long>(k.malformed_frames), static_cast<unsigned long long>(k.ambiguous_cycles),
                  static_cast<unsigned long long>(k.stale_frames), static_cast<unsigned long long>(k.cycles_without_data),
                  static_cast<unsigned long long>(k.emergencies));
    }
  }
}

/// The lift ran to its end (releasing or done), inside the paper's limits.
void expect_completed_within_limits(const Outcome& o) {
  EXPECT_TRUE(o.m.final_phase == grasp_controller::Phase::releasing || o.m.final_phase == grasp_controller::Phase::done)
      << grasp_controller::to_string(o.m.final_phase);
  EXPECT_LT(o.m.fault_at_s, 0.0);
  EXPECT_LT(o.m.force_max_n, 1.0);
  EXPECT_LT(o.m.position_max_mm, 1.0);
  EXPECT_NEAR(o.m.final_height_m, 0.5, 1e-3);  // 0.40 m + 100 mm
}

TEST(ControllerNodeMoreFaults, ForceSensorLateTwoCycles_LateCountedNeverFreshForceTermOff) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  emulator::FaultSpec spec = fault(emulator::DeviceKind::force_torque, 1, emulator::FaultKind::late, 200);
  spec.late_cycles = 2;
  const Outcome o = lift_with(hand, 1, spec);
  print("ft1 late by 2 cycles for 200 cycles at 5 s", o, hand);
  const nodes::ForceTorqueProxy& ft = *hand.bus->finger(1).force_torque;
  EXPECT_GE(ft.counters().late_frames, 200U - 2U);
  EXPECT_EQ(o.w.used_not_fresh, 0);
  EXPECT_GE(o.w.wrench_not_fresh, 200);
  EXPECT_GE(hand.controller.counters().unused_force_readings - o.unused_before, 200U);
  EXPECT_EQ(ft.state(), nodes::DeviceState::operational);
  expect_completed_within_limits(o);
}

TEST(ControllerNodeMoreFaults, JointControllerLateTwoCycles_FingerNotCommandedOnLateFeedback) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  emulator::FaultSpec spec = fault(emulator::DeviceKind::joint_controller, 1, emulator::FaultKind::late, 100);
  spec.late_cycles = 2;
  const Outcome o = lift_with(hand, 1, spec);
  print("joint1 late by 2 cycles for 100 cycles at 5 s", o, hand);
  const nodes::JointControllerProxy& joint = *hand.bus->finger(1).joint;
  EXPECT_GE(joint.counters().late_frames, 100U - 2U);
  EXPECT_EQ(o.w.commanded_stale, 0);
  EXPECT_GE(o.w.joints_not_fresh, 100);
  EXPECT_GE(hand.controller.counters().stale_joint_cycles - o.stale_before, 100U);
  EXPECT_GE(hand.bus->counters().held_setpoints, 100U);  // the set-point re-sent: the CSP drive holds it
  EXPECT_EQ(joint.state(), nodes::DeviceState::operational);
  // The lift completes without a fault, the object within 1 mm throughout, the force error within
  // 1 N before the fault and from 100 cycles after it. While finger 1 holds its set-point the
  // other two carry the object on (10 mm/s, 1 mm in the 100 ms): the force error of that window is
  // the reaction's cost, measured (2.6 N on 2026-12-12) and reported in docs/controller.md, not a
  // limit the reaction promises.
  EXPECT_TRUE(o.m.final_phase == grasp_controller::Phase::releasing || o.m.final_phase == grasp_controller::Phase::done);
  EXPECT_LT(o.m.fault_at_s, 0.0);
  EXPECT_LT(o.m.position_max_mm, 1.0);
  EXPECT_LT(o.force_before_n, 1.0);
  EXPECT_LT(o.force_after_n, 1.0);
  EXPECT_NEAR(o.m.final_height_m, 0.5, 1e-3);
}

TEST(ControllerNodeMoreFaults, DuplicateFramesOfOneFinger_CountedNoEffect) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  emulator::EmulatorConfig e = x.emulator;
  VirtualBusRig hand{config, e};
  // Both the F/T sensor and the joint controller of finger 0: every fifth frame twice for 2 s.
  emulator::FaultSpec ft = fault(emulator::DeviceKind::force_torque, 0, emulator::FaultKind::duplicate, 2000);
  ft.fraction = 0.2;
  emulator::FaultSpec joint = ft;
  joint.device.kind = emulator::DeviceKind::joint_controller;
  bool second = false;
  const Outcome o = lift_with(hand, 0, ft, [&](const grasp_controller::CycleRecord&, const grasp_controller::FingerReadings&) {
    if (!second) {
      second = hand.emulator->inject(joint, hand.now);
      ASSERT_TRUE(second);
    }
  });
  print("ft0 + joint0 duplicate 20 % for 2 s at 5 s", o, hand);
  const bus_hand::FingerProxies& p = hand.bus->finger(0);
  EXPECT_GT(p.force_torque->counters().duplicate_frames, 2000U * 2 / 10 / 2);
  EXPECT_GT(p.joint->counters().duplicate_frames, 2000U * 2 / 10 / 2);
  EXPECT_EQ(o.w.wrench_not_fresh, 0);
  EXPECT_EQ(o.w.joints_not_fresh, 0);
  EXPECT_EQ(hand.controller.counters().unused_force_readings, o.unused_before);
  expect_completed_within_limits(o);
}

TEST(ControllerNodeMoreFaults, ForceSensorCorruptLength_MalformedNeverUsed) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  emulator::FaultSpec spec = fault(emulator::DeviceKind::force_torque, 2, emulator::FaultKind::corrupt, 50);
  spec.fraction = 1.0;
  spec.corrupt_mode = emulator::CorruptMode::length;
  const Outcome o = lift_with(hand, 2, spec);
  print("ft2 corrupt (length) for 50 cycles at 5 s", o, hand);
  const nodes::ForceTorqueProxy& ft = *hand.bus->finger(2).force_torque;
  EXPECT_GE(ft.counters().malformed_frames, 50U - 1U);
  EXPECT_EQ(o.w.used_not_fresh, 0);
  EXPECT_GE(o.w.wrench_not_fresh, 50);
  EXPECT_GE(hand.controller.counters().unused_force_readings - o.unused_before, 50U);
  EXPECT_EQ(ft.state(), nodes::DeviceState::operational);
  expect_completed_within_limits(o);
}

/// Garbage payload bytes of the right length: nothing in the frame says it is garbage (a real bus
/// has its CRC; this models a sender that computes garbage). The proxy sees a SYNC-counter echo,
/// a sample counter and status bits that are random.
/// `garbage_used` counts the window's cycles answered by garbage (the first 50: a frame fault
/// acts from the SYNC after the injection) whose reading the controller used.
Outcome corrupt_payload(VirtualBusRig& hand, long* garbage_used = nullptr) {
  emulator::FaultSpec spec = fault(emulator::DeviceKind::force_torque, 2, emulator::FaultKind::corrupt, 50);
  spec.fraction = 1.0;
  spec.corrupt_mode = emulator::CorruptMode::payload;
  long seen = 0;
  return lift_with(hand, 2, spec, [&](const grasp_controller::CycleRecord& rec, const grasp_controller::FingerReadings&) {
    if (++seen <= static_cast<long>(spec.duration_cycles) && rec.force_reading_used[2] && garbage_used != nullptr)
      ++*garbage_used;
  });
}

TEST(ControllerNodeMoreFaults, ForceSensorCorruptPayload_GarbageNeverUsedLimitsHold) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  long garbage_used = 0;
  const Outcome o = corrupt_payload(hand, &garbage_used);
  print("ft2 corrupt (payload) for 50 cycles at 5 s", o, hand);
  const nodes::ProxyCounters& k = hand.bus->finger(2).force_torque->counters();
  // Each garbage frame is refused somewhere: wrong SYNC echo (late), bad value (malformed), a
  // second frame in the cycle (duplicate, ambiguous), or a sample counter behind (stale).
  EXPECT_GE(k.late_frames + k.malformed_frames + k.duplicate_frames + k.ambiguous_cycles + k.stale_frames, 50U - 1U);
  EXPECT_EQ(garbage_used, 0);  // not one garbage reading used
  EXPECT_EQ(o.w.used_not_fresh, 0);   // nor a stale one in the whole run
  EXPECT_EQ(o.w.used_saturated, 0);   // random status bits: saturated, never used
  expect_completed_within_limits(o);
}

// One garbage frame whose random sample counter is ahead of the sensor's must not make every
// genuine sample after it look old: the proxy orders samples against the last one that echoed
// its own SYNC, and follows the device after three consistent ones (ForceTorqueProxy). Before
// that fix finger 2's F/T reading stayed unused for the rest of the lift (4020 cycles).
TEST(ControllerNodeMoreFaults, ForceSensorCorruptPayload_FreshAgainAfterTheFault) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  const Outcome o = corrupt_payload(hand);
  EXPECT_LE(hand.controller.counters().unused_force_readings - o.unused_before, 50U + 10U);
  EXPECT_LE(hand.bus->finger(2).force_torque->counters().stale_frames, 10U);
}

TEST(ControllerNodeMoreFaults, BabblingIdiotAtLowerId_ControllerKeepsRunning) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  emulator::FaultSpec spec = fault(emulator::DeviceKind::tactile, 0, emulator::FaultKind::babble, 1000);
  spec.babble_id = 0x050;
  spec.babble_frames_per_cycle = 8;
  const Outcome o = lift_with(hand, 0, spec);
  print("babble 8 frames/SYNC at 0x050 for 1 s at 5 s", o, hand);
  EXPECT_GE(hand.bus->master(0).counters().frames_unclaimed, 1000U * 8U);
  EXPECT_EQ(o.w.wrench_not_fresh, 0);
  EXPECT_EQ(o.w.joints_not_fresh, 0);
  EXPECT_EQ(hand.bus->counters().incomplete_cycles, 0U);
  expect_completed_within_limits(o);
}

TEST(ControllerNodeMoreFaults, ForceSensorSaturated_ReadingsNotUsed) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  const emulator::FaultSpec spec = fault(emulator::DeviceKind::force_torque, 1, emulator::FaultKind::saturate, 100);
  const Outcome o = lift_with(hand, 1, spec);
  print("ft1 saturated (all axes) for 100 cycles at 5 s", o, hand);
  EXPECT_GE(o.w.saturated, 100);
  EXPECT_EQ(o.w.used_saturated, 0);
  EXPECT_GE(hand.controller.counters().unused_force_readings - o.unused_before, 100U);
  EXPECT_EQ(hand.bus->finger(1).force_torque->state(), nodes::DeviceState::operational);  // not a fault
  expect_completed_within_limits(o);
}

TEST(ControllerNodeMoreFaults, ForceSensorStuck_ReadingUsedTheControllerCannotKnow) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  const emulator::FaultSpec spec = fault(emulator::DeviceKind::force_torque, 0, emulator::FaultKind::stuck, 1000);
  // The fault starts at the next SYNC: the window's first reading answers the SYNC before it, the
  // second is the stuck value, and from then on every reading equals it.
  long seen = 0;
  grasp_controller::Vec6 stuck_value = grasp_controller::Vec6::Zero();
  double max_change = 0.0;
  double max_truth_dev = 0.0;
  const Outcome o = lift_with(hand, 0, spec, [&](const grasp_controller::CycleRecord&, const grasp_controller::FingerReadings& r) {
    if (++seen < 2) return;
    if (seen == 2) stuck_value = r.wrench_s;
    if (seen >= static_cast<long>(spec.duration_cycles)) return;  // the end: the live reading again
    max_change = std::max(max_change, (r.wrench_s - stuck_value).norm());
    const kinematics::Vec3 truth{hand.emulator->state().fingers[0].true_wrench_sensor.head<3>()};
    const kinematics::Vec3 read{r.wrench_s.head<3>()};
    max_truth_dev = std::max(max_truth_dev, (truth - read).norm());
  });
  print("ft0 stuck (at its reading) for 1 s at 5 s", o, hand);
  std::printf("  stuck reading change %.6f, |truth - reading| max %.4f N\n", max_change, max_truth_dev);
  EXPECT_EQ(max_change, 0.0);  // the value, exactly
  EXPECT_EQ(o.w.force_used, o.w.cycles);  // fresh, not saturated, not faulty: used
  EXPECT_EQ(hand.controller.counters().unused_force_readings, o.unused_before);
  expect_completed_within_limits(o);
}

TEST(ControllerNodeMoreFaults, ForceSensorBiased_UsedMeasuredErrorSmallTruthOffByTheBias) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  constexpr double kBiasN = 0.5;  // on the sensor's z (its normal axis)
  emulator::FaultSpec spec = fault(emulator::DeviceKind::force_torque, 0, emulator::FaultKind::bias, 1000);
  spec.values = {0.0, 0.0, kBiasN, 0.0, 0.0, 0.0};
  spec.values_given = true;
  double offset_min = 1e9;
  double offset_max = 0.0;
  double offset_dev_max = 0.0;
  double measured_max = 0.0;
  long late_window = 0;
  const Outcome o = lift_with(hand, 0, spec, [&](const grasp_controller::CycleRecord& rec, const grasp_controller::FingerReadings& r) {
    if (++late_window < 2 || late_window >= static_cast<long>(spec.duration_cycles)) return;  // the fault's own cycles
    const kinematics::Vec3 truth{hand.emulator->state().fingers[0].true_wrench_sensor.head<3>()};
    const kinematics::Vec3 read{r.wrench_s.head<3>()};
    const kinematics::Vec3 off{read - truth};
    const kinematics::Vec3 bias{0.0, 0.0, kBiasN};
    offset_min = std::min(offset_min, off.norm());
    offset_max = std::max(offset_max, off.norm());
    offset_dev_max = std::max(offset_dev_max, (off - bias).norm());
    if (late_window < 200) return;  // after the controller's response to the step
    const kinematics::Vec3 d{rec.x_desired[0].head<3>()};
    const kinematics::Vec3 m{rec.x_measured[0].head<3>()};
    const double e = (d - m).norm();
    measured_max = std::max(measured_max, e);
  });
  print("ft0 biased 0.5 N on z for 1 s at 5 s", o, hand);
  std::printf("  |reading - truth| %.4f..%.4f N, |reading - truth - bias| max %.4f N; measured error max %.4f N\n",
              offset_min, offset_max, offset_dev_max, measured_max);
  EXPECT_EQ(o.w.force_used, o.w.cycles);
  EXPECT_EQ(hand.controller.counters().unused_force_readings, o.unused_before);
  // The controller regulates what it reads: the measured force error stays within the paper's
  // 1 N (the whole run, the bias's step included). The plant's true force is off by the bias: the
  // reading minus the truth is b on the sensor's z within the noise and quantization (0.1 N), so
  // the true force error is b within the measured one. The controller cannot know.
  EXPECT_LT(measured_max, 1.0);
  EXPECT_LT(offset_dev_max, 0.1);
  EXPECT_GT(offset_min, kBiasN - 0.1);
  EXPECT_LT(offset_max, kBiasN + 0.1);
  expect_completed_within_limits(o);
}

TEST(ControllerNodeMoreFaults, JointStopsFollowing_FollowingErrorEmcyFaultOtherFingersCommanded) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  emulator::FaultSpec spec = fault(emulator::DeviceKind::joint_controller, 0, emulator::FaultKind::stop_following, 0);
  spec.joint = 1;
  double emcy_at_s = -1.0;
  const Outcome o = lift_with(hand, 0, spec, [&](const grasp_controller::CycleRecord& rec, const grasp_controller::FingerReadings&) {
    if (emcy_at_s < 0.0 && hand.bus->finger(0).joint->counters().emergencies > 0) emcy_at_s = rec.time_s;
  });
  print("joint0 joint 1 stops following at 5 s", o, hand);
  const nodes::JointControllerProxy& joint = *hand.bus->finger(0).joint;
  std::printf("  last EMCY 0x%04x reg 0x%02x at %.3f s; fault at %.3f s\n",
              static_cast<unsigned>(joint.last_emergency().error_code),
              static_cast<unsigned>(joint.last_emergency().error_register), emcy_at_s, o.m.fault_at_s);
  // The controller cannot see the held joint as a fault until the drive's following-error window
  // (0.05 rad) is passed, which at this joint's speed takes over a second; then the EMCY, and the
  // fault within 10 ms of it.
  EXPECT_GT(emcy_at_s, kInjectAtS);
  EXPECT_GE(o.m.fault_at_s, emcy_at_s);
  EXPECT_LT(o.m.fault_at_s, emcy_at_s + 0.01);
  EXPECT_LT(o.force_before_n, 1.0);
  EXPECT_GE(joint.counters().emergencies, 1U);
  EXPECT_EQ(joint.last_emergency().error_code, 0x8611U);  // following error (docs/emulator.md)
  EXPECT_EQ(joint.last_emergency().manufacturer[0], 1U);  // byte 0: the joint that stopped
  EXPECT_EQ(joint.state(), nodes::DeviceState::fault);
  const grasp_controller::CycleRecord& last = hand.record();
  ASSERT_EQ(last.decision.phase, grasp_controller::Phase::fault);
  EXPECT_EQ(last.decision.cause, grasp_controller::FaultCause::device_fault);
  EXPECT_EQ(last.decision.fault_finger, 0);
  EXPECT_FALSE(last.commands[0].send);
  EXPECT_TRUE(last.commands[1].send);
  EXPECT_TRUE(last.commands[2].send);
  EXPECT_DOUBLE_EQ(last.decision.trajectory_time_s, o.trajectory_at_fault);
  EXPECT_NEAR(o.m.final_height_m, o.m.height_at_fault_m, 2e-3);
}

}  // namespace
}  // namespace handrig::rig_control::testing
