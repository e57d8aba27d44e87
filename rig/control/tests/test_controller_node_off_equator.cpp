// The off-equator lift (rig/experiments/off-equator-lift.yaml, u_o = 12, -8, 15 deg) with the
// emulator configured as `rig run` configures it on the bus (rig_resolve::emulator_yaml read back by
// rig emulate's parser), against the same experiment in process. Before the conversion of
// (u_o, v_o) to a contact site had one home, the bus's emulator took u_o for the latitude and
// grasped the mirror image of what the controller and the in-process plant assumed.

#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "handrig/rig_control/control_config.hpp"
#include "handrig/rig_emulate/emulate_config.hpp"
#include "handrig/rig_resolve/resolve.hpp"
#include "lift_metrics.hpp"

namespace handrig::rig_control::testing {
namespace {

constexpr const char* kFile = HANDRIG_EXPERIMENTS_DIR "/off-equator-lift.yaml";

rig_experiment::ManipulationExperiment off_equator() {
  return rig_experiment::parse_manipulation(YAML::LoadFile(kFile), kFile);
}

TEST(OffEquatorLift, TheBusPlantGraspsWhereTheExperimentSays_AndTracksAsInProcess) {
  const rig_experiment::ManipulationExperiment e = off_equator();
  const ResolvedExperiment x = resolve_experiment(e);
  const ControlConfig& config = x.control;
  VirtualBusRig hand{config, x.emulator};

  // By hand: the file lists the contacts in the fingers' order; contact i's fingertip centre lies
  // on the outward normal at R + r_f - depth, with z = z_c - (R + r_f - depth) sin u_o (u_o > 0
  // south) and the azimuth v_o.
  const hand_plant::HandPlantConfig plant_defaults{};
  const double reach = e.object_radius_m + plant_defaults.world.fingertip_radius_m - e.squeeze_depth_m;
  constexpr double kDeg = std::numbers::pi / 180.0;
  for (std::size_t f = 0; f < grasp_controller::kFingers; ++f) {
    const double u = e.contacts_deg[f][0] * kDeg;
    const double v = e.contacts_deg[f][1] * kDeg;
    const kinematics::Vec3 expected{reach * std::cos(u) * std::cos(v), reach * std::cos(u) * std::sin(v),
                             e.object_center_m[2] - reach * std::sin(u)};
    const kinematics::Vec3 tip = hand.emulator->state().fingers[f].fingertip_pose_w.translation;
    EXPECT_LT((tip - expected).norm(), 1e-6) << "finger " << f << " at " << tip.transpose() << ", expected "
                                             << expected.transpose();
  }

  const LiftMetrics bus = run(hand, [](const auto&, bool) {});
  bus.print("off-equator lift on the bus");

  rig_loop::InProcessRun in_process{rig_resolve::in_process_config(e)};
  LiftMetrics local{};
  bool more = true;
  while (more) {
    more = in_process.step();
    local.add(*in_process.sample().controller, *in_process.sample().plant, true);
  }
  local.print("off-equator lift in process");

  // Both reach the release at the paper's limits, measured on the plants' truth.
  EXPECT_EQ(bus.final_phase, grasp_controller::Phase::releasing);
  EXPECT_EQ(local.final_phase, grasp_controller::Phase::releasing);
  EXPECT_LT(bus.force_max_n, 1.0);
  EXPECT_LT(bus.position_max_mm, 1.0);
  EXPECT_LT(local.force_max_n, 1.0);
  EXPECT_LT(local.position_max_mm, 1.0);
  // 100 mm above the start, and the same lift: the two runs differ in the tactile scans' and the
  // feedback's timing only.
  EXPECT_NEAR(bus.final_height_m, e.object_center_m[2] + 0.1, 1e-3);
  EXPECT_NEAR(bus.final_height_m, local.final_height_m, 0.5e-3);
  EXPECT_NEAR(bus.position_max_mm, local.position_max_mm, 0.5);
  // Regression bounds: 1.5 x what each measured on 2026-12-20 (0.183 and 0.163 mm).
  EXPECT_LT(bus.position_max_mm, 1.5 * 0.183);
  EXPECT_LT(local.position_max_mm, 1.5 * 0.163);
}

// command_mode: velocity behaves alike on the bus and in process (issue: it was read for `rig
// control` and ignored in process). CSV's velocity loops yield under the squeeze, so in both the
// grasp is lost within tens of ms of each other, where CSP completes the lift (above).
TEST(VelocityMode, LosesTheGraspOnTheBusAsInProcess) {
  rig_experiment::ManipulationExperiment e = rig_experiment::parse_manipulation(
      YAML::LoadFile(HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml"), "paper-lift.yaml");
  e.command_mode = "velocity";
  e.motion_duration_s = 1.0;
  e.max_duration_s = 3.0;
  rig_experiment::ManipulationExperiment on_bus = e;
  on_bus.run_on_after_fault_s = 0.0;  // the bus run ends at the fault
  const ResolvedExperiment x = resolve_experiment(on_bus);
  const ControlConfig& config = x.control;
  ASSERT_EQ(config.controller.manipulation.command_mode, manipulation::CommandMode::velocity);
  VirtualBusRig hand{config, x.emulator};
  grasp_controller::FaultCause bus_cause{grasp_controller::FaultCause::none};
  const LiftMetrics bus = run(hand, [&](const grasp_controller::CycleRecord& rec, bool stepped) {
    if (stepped && rec.decision.phase == grasp_controller::Phase::fault && bus_cause == grasp_controller::FaultCause::none)
      bus_cause = rec.decision.cause;
  });
  bus.print("velocity mode on the bus");
  std::printf("velocity mode on the bus: fault at %.3f s (%s)\n", bus.fault_at_s, grasp_controller::to_string(bus_cause));

  const rig_loop::InProcessConfig local_config = rig_resolve::in_process_config(e);
  ASSERT_EQ(local_config.controller.manipulation.command_mode, manipulation::CommandMode::velocity);
  rig_loop::InProcessRun local{local_config};
  double local_fault_s = -1.0;
  grasp_controller::FaultCause local_cause{grasp_controller::FaultCause::none};
  while (local.step()) {
    const grasp_controller::CycleRecord& rec = *local.sample().controller;
    if (rec.decision.phase == grasp_controller::Phase::fault && local_fault_s < 0.0) {
      local_fault_s = rec.time_s;
      local_cause = rec.decision.cause;
    }
  }
  std::printf("velocity mode in process: fault at %.3f s (%s)\n", local_fault_s, grasp_controller::to_string(local_cause));
  EXPECT_EQ(bus_cause, grasp_controller::FaultCause::grasp_lost);
  EXPECT_EQ(local_cause, grasp_controller::FaultCause::grasp_lost);
  EXPECT_GT(bus.fault_at_s, 0.0);
  EXPECT_LT(bus.fault_at_s, 0.3);
  EXPECT_LT(local_fault_s, 0.3);
  // The bus's bring-up (4 SYNCs) and its feedback one cycle older shift the timing a little.
  EXPECT_NEAR(bus.fault_at_s, local_fault_s, 0.05);
}

}  // namespace
}  // namespace handrig::rig_control::testing
