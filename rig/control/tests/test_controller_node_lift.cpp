// The controller node against the emulated hand on the in-process bus, in lockstep: the paper's
// first experiment (rig/experiments/paper-lift.yaml: object at 0.40 m, the paper's initial
// grasp, 0.5 s settle, 100 mm in 10 s, 0.5 s hold) over the bus, with the paper's limits
// (Sec. VIII: contact-force tracking error under 1.0 N, object position error under 1.0 mm)
// after the first 0.5 s; the object error from the emulator's plant truth.

#include <gtest/gtest.h>

#include "handrig/rig_control/control_config.hpp"
#include "lift_metrics.hpp"

namespace handrig::rig_control::testing {
namespace {

ResolvedExperiment paper_lift() { return load_experiment(HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml"); }

TEST(ControllerNodeOnBus, PaperLift_TracksForcesWithin1NAndTheObjectWithin1mm) {
  const ResolvedExperiment x = paper_lift();
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  const LiftMetrics m = run(hand, [](const auto&, bool) {});
  m.print("paper-lift on the bus");
  // Bring-up: NMT start with SYNC 1, the CiA 402 sequence one step a cycle: operational at the
  // 4th SYNC (docs/protocol.md "Bring-up"); the supervisor leaves bring_up in that cycle.
  EXPECT_EQ(m.bring_up_cycles, 4);
  EXPECT_EQ(m.final_phase, grasp_controller::Phase::releasing);
  EXPECT_LT(m.force_max_n, 1.0);
  EXPECT_LT(m.position_max_mm, 1.0);
  // 100 mm above the start: the reference's end point, independently of the controller.
  EXPECT_NEAR(m.final_height_m, config.object_position_m.z() + 0.1, 1e-3);

  const bus_hand::BusHand& node = *hand.bus;
  EXPECT_EQ(node.counters().incomplete_cycles, 0U);
  EXPECT_EQ(node.counters().receive_errors, 0U);
  EXPECT_EQ(hand.controller.counters().stale_joint_cycles, 0U);
  EXPECT_EQ(hand.controller.supervisor().counters().infeasible_cycles, 0U);
  for (std::size_t f = 0; f < grasp_controller::kFingers; ++f) {
    const bus_hand::FingerProxies& p = node.finger(f);
    EXPECT_EQ(p.joint->counters().late_frames, 0U) << f;
    EXPECT_EQ(p.force_torque->counters().late_frames, 0U) << f;
    EXPECT_EQ(p.tactile->counters().late_frames, 0U) << f;
    EXPECT_EQ(p.tactile->scans_incomplete(), 0U) << f;
    EXPECT_EQ(p.joint->counters().emergencies, 0U) << f;
    EXPECT_EQ(p.force_torque->lost_samples(), 0U) << f;
    EXPECT_EQ(p.joint->refused_commands(), 0U) << f;
  }
}

}  // namespace
}  // namespace handrig::rig_control::testing

namespace handrig::rig_control::testing {
namespace {

TEST(ControllerNodeOnBus, PaperLiftBusPerFinger_ThreeMastersSameLimits) {
  rig_experiment::ManipulationExperiment e =
      rig_experiment::parse_manipulation(YAML::LoadFile(HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml"), "paper-lift.yaml");
  e.bus_layout = "bus_per_finger";  // the protocol's default layout
  const ResolvedExperiment x = resolve_experiment(e);
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};
  ASSERT_EQ(hand.bus->channel_count(), 3U);
  const LiftMetrics m = run(hand, [](const auto&, bool) {});
  m.print("paper-lift, one bus per finger");
  EXPECT_EQ(m.bring_up_cycles, 4);
  EXPECT_EQ(m.final_phase, grasp_controller::Phase::releasing);
  EXPECT_LT(m.force_max_n, 1.0);
  EXPECT_LT(m.position_max_mm, 1.0);
  EXPECT_EQ(hand.bus->counters().incomplete_cycles, 0U);
  for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(hand.bus->master(c).counters().frames_unclaimed, 0U) << c;
}

}  // namespace
}  // namespace handrig::rig_control::testing
