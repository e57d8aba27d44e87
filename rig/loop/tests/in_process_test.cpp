// The controller against the plant without the bus: the paper's experiments with the limits the
// paper reports (Sec. VIII: contact-force tracking error under 1.0 N, object displacement error
// under 1.0 mm), and the documented reaction to a lost force sensor.
#include "handrig/rig_loop/in_process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace handrig::rig_loop {
namespace {

InProcessConfig paper_lift_config() {
  InProcessConfig c{};
  c.grasp = paper_initial_grasp(c.plant.geometry);
  // The controller models the plant it runs (InProcessRun refuses a config that does not; from an
  // experiment rig_resolve::in_process_config sets these).
  c.controller.geometry = c.plant.geometry;
  c.controller.manipulation.object_radius_m = c.plant.world.object_radius_m;
  c.controller.manipulation.fingertip_radius_m = c.plant.world.fingertip_radius_m;
  c.controller.object_mass_kg = c.plant.world.object_mass_kg;
  c.controller.gravity_m_s2 = c.plant.world.gravity_m_per_s2;
  c.controller.manipulation.joints.cycle_s = c.plant.sync_period_s;
  c.controller.motion.object_start_w.rotation = kinematics::Mat3::Identity();
  c.controller.motion.object_start_w.translation = c.grasp.object_center_w_m;
  // The bus's tactile codes (docs/protocol.md: 8 bits, 0.4 kPa a count).
  c.plant.tactile.bits = 8;
  c.plant.tactile.full_scale_pressure_pa = 255 * 400.0;
  c.controller.manipulation.tactile.pascal_per_count = 400.0;
  c.controller.supervisor.grasp_settle_s = 0.5;
  c.controller.supervisor.motion_duration_s = 10.0;
  c.controller.supervisor.hold_s = 0.5;
  c.controller.motion.amount = 0.1;  // 100 mm along z_W
  c.max_duration_s = 12.0;
  return c;
}

struct Errors {
  double force_max_n{0.0};
  double force_rms_n{0.0};
  double position_max_mm{0.0};
  double position_rms_mm{0.0};
  double final_height_m{0.0};
  long cycles{0};
  grasp_controller::Phase final_phase{grasp_controller::Phase::bring_up};
};

// Force error: |x_i^d - x_i| over fingers and cycles after the first 0.5 s (the paper's measure,
// with x_i from the F/T sensors). Object error: the plant's true centre against the reference.
Errors run(InProcessRun& r) {
  Errors e{};
  double force_sq{0.0};
  double position_sq{0.0};
  long force_n{0};
  long position_n{0};
  while (r.step()) {
    const InProcessSample s{r.sample()};
    const grasp_controller::CycleRecord& rec{*s.controller};
    e.final_phase = rec.decision.phase;
    if (rec.time_s < 0.5) continue;
    for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
      const double err{(rec.x_desired[i] - rec.x_measured[i]).head<3>().norm()};
      e.force_max_n = std::max(e.force_max_n, err);
      force_sq += err * err;
      ++force_n;
    }
    const double dp_mm{(s.plant->object.position_m - rec.object_desired_w.translation).norm() * 1e3};
    e.position_max_mm = std::max(e.position_max_mm, dp_mm);
    position_sq += dp_mm * dp_mm;
    ++position_n;
  }
  EXPECT_FALSE(r.plant_failed());
  e.force_rms_n = std::sqrt(force_sq / static_cast<double>(std::max(1L, force_n)));
  e.position_rms_mm = std::sqrt(position_sq / static_cast<double>(std::max(1L, position_n)));
  e.final_height_m = r.plant().state().object.position_m.z();
  e.cycles = r.cycles();
  std::printf("cycles %ld, force error max %.3f N rms %.3f N, object error max %.3f mm rms %.3f mm, z %.4f m\n",
              e.cycles, e.force_max_n, e.force_rms_n, e.position_max_mm, e.position_rms_mm, e.final_height_m);
  return e;
}

TEST(InProcess, PaperLift_TracksForcesWithin1NAndTheObjectWithin1mm) {
  InProcessRun r{paper_lift_config()};
  const Errors e{run(r)};
  EXPECT_EQ(e.final_phase, grasp_controller::Phase::holding);
  EXPECT_LT(e.force_max_n, 1.0);
  EXPECT_LT(e.position_max_mm, 1.0);
  // 100 mm above the start (the reference's end point, independently of the controller).
  EXPECT_NEAR(e.final_height_m, paper_lift_config().grasp.object_center_w_m.z() + 0.1, 1e-3);
  EXPECT_EQ(r.controller().supervisor().counters().infeasible_cycles, 0U);
}

TEST(InProcess, ForceSensorLostMidLift_MotionStopsAndTheOtherFingersHold) {
  InProcessConfig c{paper_lift_config()};
  c.run_on_after_fault_s = 1.0;
  InProcessRun r{c};
  double z_at_fault{0.0};
  double t_fault{-1.0};
  while (r.step()) {
    const InProcessSample s{r.sample()};
    if (s.controller->time_s >= 5.0 && t_fault < 0.0) {
      r.set_force_sensor_silent(0, true, true);
      t_fault = s.controller->time_s;
    }
    if (s.controller->decision.phase == grasp_controller::Phase::fault && z_at_fault == 0.0)
      z_at_fault = s.plant->object.position_m.z();
  }
  const grasp_controller::CycleRecord& last{*r.sample().controller};
  EXPECT_EQ(last.decision.phase, grasp_controller::Phase::fault);
  EXPECT_EQ(last.decision.cause, grasp_controller::FaultCause::device_lost);
  EXPECT_EQ(last.decision.fault_finger, 0);
  EXPECT_FALSE(last.commands[0].send);
  EXPECT_TRUE(last.commands[1].send);
  EXPECT_TRUE(last.commands[2].send);
  // The motion stopped: a second later the object is where the fault found it, not dropped and
  // not lifted on (a quintic lift moves ~10 mm/s at t = 5 s).
  EXPECT_NEAR(r.plant().state().object.position_m.z(), z_at_fault, 2e-3);
}

// The message InProcessRun refuses `c` with ("" if it takes it).
std::string refusal(const InProcessConfig& c) {
  try {
    InProcessRun r{c};
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(InProcess, ControllerModelDiffersFromThePlant_IsRefusedNamingTheField) {
  EXPECT_EQ(refusal(paper_lift_config()), "");
  InProcessConfig c{paper_lift_config()};
  c.controller.manipulation.object_radius_m = c.plant.world.object_radius_m + 0.01;
  EXPECT_NE(refusal(c).find("InProcessConfig.controller.manipulation.object_radius_m"), std::string::npos)
      << refusal(c);
  // A misjudged mass is a belief the experiment sets (controller.object_mass_kg), not a bad model.
  InProcessConfig m{paper_lift_config()};
  m.controller.object_mass_kg = m.plant.world.object_mass_kg * 1.4;
  EXPECT_EQ(refusal(m), "");
  InProcessConfig t{paper_lift_config()};
  t.controller.manipulation.tactile.pascal_per_count = 4.0e5 / 4095.0;  // 12-bit codes, the plant's are 8-bit
  EXPECT_NE(refusal(t).find("manipulation.tactile.pascal_per_count"), std::string::npos) << refusal(t);
}

}  // namespace
}  // namespace handrig::rig_loop
