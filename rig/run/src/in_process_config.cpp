#include "handrig/rig_run/manipulation_experiment.hpp"

#include "handrig/gfo/solver.hpp"

#include <numbers>

namespace handrig::rig_run {

rig_loop::InProcessConfig in_process_config(const ManipulationExperiment& e) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  rig_loop::InProcessConfig c{};
  c.plant.sync_period_s = e.control_period_s;
  c.plant.world.object_radius_m = e.object_radius_m;
  c.plant.world.object_mass_kg = e.object_mass_kg;
  c.plant.world.surface.friction_coefficient = e.plant_mu;

  std::array<manip::Vec2, hand::kFingers> contacts{};
  for (std::size_t i = 0; i < hand::kFingers; ++i)
    contacts[i] = manip::Vec2{e.contacts_deg[i][0] * kDeg, e.contacts_deg[i][1] * kDeg};
  c.grasp = rig_loop::nearest_finger_grasp(c.plant.geometry, contacts);
  c.grasp.object_center_w_m = kin::Vec3{e.object_center_m[0], e.object_center_m[1], e.object_center_m[2]};
  c.grasp.squeeze_depth_m = e.squeeze_depth_m;

  control::GraspControllerConfig& k = c.controller;
  k.solver.algorithm = *gfo::algorithm_from_string(e.algorithm);
  k.representation = e.representation == "bhm" ? gfo::Representation::BHM : gfo::Representation::HHM;
  k.friction_mu = e.controller_mu;
  manip::ComplianceMatrix compliance{manip::ComplianceMatrix::Zero()};
  compliance.topLeftCorner<3, 3>() = e.compliance_m_per_n_s * kin::Mat3::Identity();
  k.manipulation.compliance = {compliance, compliance, compliance};
  k.supervisor.bring_up_timeout_s = e.bring_up_timeout_s;
  k.supervisor.grasp_settle_s = e.grasp_settle_s;
  k.supervisor.motion_duration_s = e.motion_duration_s;
  k.supervisor.hold_s = e.hold_s;
  k.supervisor.release_s = e.release_s;
  for (int j = 0; j < 6; ++j) k.motion.unit_twist_w(j) = e.twist[static_cast<std::size_t>(j)];
  k.motion.amount = e.amount;
  k.motion.regrasp = e.regrasp;
  k.manipulation.command_mode =
      e.command_mode == "velocity" ? manip::CommandMode::Velocity : manip::CommandMode::Position;

  c.max_duration_s = e.max_duration_s;
  c.run_on_after_fault_s = e.run_on_after_fault_s;
  return c;
}

}  // namespace handrig::rig_run
