// Faults on the bus during the paper's lift, each with the reaction docs/controller.md documents
// ("Reactions to bad conditions", "On the bus"): a finger's F/T sensor silent mid-lift, 5 % loss
// of one finger's frames, a joint controller's EMCY fault. The emulator injects them (its
// frame-level and hardware-level faults, docs/emulator.md); the controller sees only the bus.

#include <gtest/gtest.h>

#include <cmath>

#include "handrig/rig_control/control_config.hpp"
#include "lift_metrics.hpp"

namespace handrig::rig_control::testing {
namespace {

ResolvedExperiment paper_lift() { return load_experiment(HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml"); }

emulator::FaultSpec fault(emulator::DeviceKind kind, std::uint8_t finger, emulator::FaultKind what) {
  emulator::FaultSpec spec{};
  spec.device = {.kind = kind, .finger = finger};
  spec.kind = what;
  return spec;
}

TEST(ControllerNodeFaults, ForceSensorSilentMidLift_LostThenFaultMotionStopsOtherFingersHold) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  bool injected = false;
  double trajectory_at_fault = -1.0;
  bool used_stale = false;
  const LiftMetrics m = run(hand,
                            [&](const grasp_controller::CycleRecord& rec, bool stepped) {
                              if (!stepped) return;
                              if (!injected && rec.time_s >= 5.0) {
                                ASSERT_TRUE(hand.emulator->inject(
                                    fault(emulator::DeviceKind::force_torque, 0, emulator::FaultKind::silent), hand.now));
                                injected = true;
                              }
                              // Never a reading that did not answer this SYNC.
                              if (rec.force_reading_used[0] && !hand.inputs().fingers[0].wrench_fresh) used_stale = true;
                              if (rec.decision.phase == grasp_controller::Phase::fault && trajectory_at_fault < 0.0)
                                trajectory_at_fault = rec.decision.trajectory_time_s;
                            });
  m.print("ft0 silent at 5 s");
  const grasp_controller::CycleRecord& last = hand.record();
  EXPECT_FALSE(used_stale);
  EXPECT_EQ(hand.bus->finger(0).force_torque->state(), nodes::DeviceState::lost);
  EXPECT_EQ(last.decision.phase, grasp_controller::Phase::fault);
  EXPECT_EQ(last.decision.cause, grasp_controller::FaultCause::device_lost);
  EXPECT_EQ(last.decision.fault_finger, 0);
  // Lost after the heartbeat consumer's 150 ms (a heartbeat every 100 ms: 150..250 ms after the
  // last one that came), not before.
  EXPECT_GT(m.fault_at_s, 5.0 + 0.05);
  EXPECT_LT(m.fault_at_s, 5.0 + 0.26);
  EXPECT_FALSE(last.commands[0].send);
  EXPECT_TRUE(last.commands[1].send);
  EXPECT_TRUE(last.commands[2].send);
  EXPECT_DOUBLE_EQ(last.decision.trajectory_time_s, trajectory_at_fault);  // the motion's clock froze
  // A second later the object is where the fault found it (the lift moves ~10 mm/s at 5 s).
  EXPECT_NEAR(m.final_height_m, m.height_at_fault_m, 2e-3);
  // Before the fault the lift was within the paper's limits.
  EXPECT_LT(m.force_max_n, 1.0);
  EXPECT_LT(m.position_max_mm, 1.0);
  // The silent sensor cost one incomplete wait, not one per cycle.
  EXPECT_EQ(hand.bus->counters().incomplete_cycles, 1U);
  EXPECT_GT(hand.controller.counters().unused_force_readings, 0U);
}

TEST(ControllerNodeFaults, FivePercentFrameLossOnOneFinger_CountedNeverStale_LostHeartbeatIsAFault) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  emulator::EmulatorConfig e = x.emulator;
  for (const emulator::DeviceKind kind :
       {emulator::DeviceKind::joint_controller, emulator::DeviceKind::force_torque, emulator::DeviceKind::tactile}) {
    emulator::FaultSpec spec = fault(kind, 1, emulator::FaultKind::drop);
    spec.fraction = 0.05;
    spec.start_cycle = 1000;  // from t = 1 s, during the lift
    e.faults.push_back(spec);
  }
  VirtualBusRig hand{config, e};
  bool used_stale_force = false;
  bool commanded_on_stale_joints = false;
  long cycles_with_loss = 0;
  const LiftMetrics m = run(hand,
                            [&](const grasp_controller::CycleRecord& rec, bool stepped) {
                              if (!stepped) return;
                              const grasp_controller::FingerReadings& r = hand.inputs().fingers[1];
                              if (rec.force_reading_used[1] && !r.wrench_fresh) used_stale_force = true;
                              if (rec.commands[1].send && !r.joints_fresh) commanded_on_stale_joints = true;
                              if (!r.wrench_fresh || !r.joints_fresh) ++cycles_with_loss;
                            });
  m.print("5 % frame loss on finger 1");
  const bus_hand::FingerProxies& p = hand.bus->finger(1);
  // Counted where the protocol counts them, and never used as this cycle's data.
  EXPECT_FALSE(used_stale_force);
  EXPECT_FALSE(commanded_on_stale_joints);
  EXPECT_GT(cycles_with_loss, 0);
  EXPECT_GT(p.force_torque->lost_samples(), 0U);
  EXPECT_GT(p.joint->counters().cycles_without_data, 0U);
  EXPECT_GT(hand.bus->counters().incomplete_cycles, 0U);
  EXPECT_GT(hand.bus->counters().held_setpoints, 0U);  // stale joints: the set-point held, re-sent
  // docs/controller.md: the heartbeat consumer's 150 ms is 1.5 heartbeat periods, so one lost
  // heartbeat of finger 1's devices makes that device lost: at 5 % loss of ~30 heartbeats a
  // second that comes within the lift, and the reaction is the fault's.
  const grasp_controller::CycleRecord& last = hand.record();
  ASSERT_EQ(last.decision.phase, grasp_controller::Phase::fault);
  EXPECT_EQ(last.decision.cause, grasp_controller::FaultCause::device_lost);
  EXPECT_EQ(last.decision.fault_finger, 1);
  EXPECT_FALSE(last.commands[1].send);
  EXPECT_TRUE(last.commands[0].send);
  EXPECT_TRUE(last.commands[2].send);
  // Until the fault the lift stayed within the paper's limits.
  EXPECT_LT(m.force_max_n, 1.0);
  EXPECT_LT(m.position_max_mm, 1.0);
}

TEST(ControllerNodeFaults, JointControllerEmcyFault_DeviceFaultMotionStopsOtherFingersCommanded) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  bool injected = false;
  double trajectory_at_fault = -1.0;
  const LiftMetrics m = run(hand,
                            [&](const grasp_controller::CycleRecord& rec, bool stepped) {
                              if (!stepped) return;
                              if (!injected && rec.time_s >= 5.0) {
                                ASSERT_TRUE(hand.emulator->inject(
                                    fault(emulator::DeviceKind::joint_controller, 2, emulator::FaultKind::emcy), hand.now));
                                injected = true;
                              }
                              if (rec.decision.phase == grasp_controller::Phase::fault && trajectory_at_fault < 0.0)
                                trajectory_at_fault = rec.decision.trajectory_time_s;
                            });
  m.print("joint2 EMCY at 5 s");
  const nodes::JointControllerProxy& joint = *hand.bus->finger(2).joint;
  EXPECT_GE(joint.counters().emergencies, 1U);
  EXPECT_NE(joint.last_emergency().error_register, 0U);  // a fault, not an event
  EXPECT_EQ(joint.state(), nodes::DeviceState::fault);
  const grasp_controller::CycleRecord& last = hand.record();
  EXPECT_EQ(last.decision.phase, grasp_controller::Phase::fault);
  EXPECT_EQ(last.decision.cause, grasp_controller::FaultCause::device_fault);
  EXPECT_EQ(last.decision.fault_finger, 2);
  // Within a few cycles of the injection (EMCY at the next SYNC).
  EXPECT_GE(m.fault_at_s, 5.0);
  EXPECT_LT(m.fault_at_s, 5.01);
  EXPECT_FALSE(last.commands[2].send);
  EXPECT_TRUE(last.commands[0].send);
  EXPECT_TRUE(last.commands[1].send);
  EXPECT_DOUBLE_EQ(last.decision.trajectory_time_s, trajectory_at_fault);
  EXPECT_LT(m.force_max_n, 1.0);
  EXPECT_LT(m.position_max_mm, 1.0);
}

}  // namespace
}  // namespace handrig::rig_control::testing
