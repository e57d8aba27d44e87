#include "handrig/rig_resolve/resolve.hpp"

#include "handrig/gfo/solver.hpp"

#include <numbers>

namespace handrig::rig_resolve {

using rig_experiment::ManipulationExperiment;

control::GraspControllerConfig controller_config(const ManipulationExperiment& e) {
  control::GraspControllerConfig k{};
  k.solver.algorithm = *gfo::algorithm_from_string(e.algorithm);  // a name the reader checked
  k.representation = e.representation == "bhm" ? gfo::Representation::BHM : gfo::Representation::HHM;
  k.friction_mu = e.controller_mu;
  manip::ComplianceMatrix compliance{manip::ComplianceMatrix::Zero()};
  compliance.topLeftCorner<3, 3>() = e.compliance_m_per_n_s * kin::Mat3::Identity();
  k.manipulation.compliance = {compliance, compliance, compliance};
  k.manipulation.object_radius_m = e.object_radius_m;
  k.object_mass_kg = e.object_mass_kg;
  k.supervisor.bring_up_timeout_s = e.bring_up_timeout_s;
  k.supervisor.grasp_settle_s = e.grasp_settle_s;
  k.supervisor.motion_duration_s = e.motion_duration_s;
  k.supervisor.hold_s = e.hold_s;
  k.supervisor.release_s = e.release_s;
  k.supervisor.grasp_lost_after_s = e.grasp_lost_after_s;
  k.grasp_loss.min_normal_force_share = e.grasp_lost_min_normal_force_share;
  k.grasp_loss.min_checked_normal_force_n = e.grasp_lost_min_checked_normal_force_n;
  k.motion.object_start_w.rotation = kin::Mat3::Identity();
  k.motion.object_start_w.translation = kin::Vec3{e.object_center_m[0], e.object_center_m[1], e.object_center_m[2]};
  for (int j = 0; j < 6; ++j) k.motion.unit_twist_w(j) = e.twist[static_cast<std::size_t>(j)];
  k.motion.amount = e.amount;
  k.motion.regrasp = e.regrasp;
  k.manipulation.command_mode =
      e.command_mode == "velocity" ? manip::CommandMode::Velocity : manip::CommandMode::Position;
  return k;
}

std::array<manip::Vec2, hand::kFingers> initial_contacts_rad(const ManipulationExperiment& e,
                                                             const hand::HandGeometry& geometry) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  std::array<manip::Vec2, hand::kFingers> contacts{};
  for (std::size_t i = 0; i < hand::kFingers; ++i)
    contacts[i] = manip::Vec2{e.contacts_deg[i][0] * kDeg, e.contacts_deg[i][1] * kDeg};
  return rig_loop::nearest_finger_grasp(geometry, contacts).alpha_o;
}

rig_loop::InProcessConfig in_process_config(const ManipulationExperiment& e) {
  rig_loop::InProcessConfig c{};
  c.plant.sync_period_s = e.control_period_s;
  c.plant.world.object_radius_m = e.object_radius_m;
  c.plant.world.object_mass_kg = e.object_mass_kg;
  c.plant.world.surface.friction_coefficient = e.plant_mu;

  c.grasp.alpha_o = initial_contacts_rad(e, c.plant.geometry);
  c.grasp.object_center_w_m = kin::Vec3{e.object_center_m[0], e.object_center_m[1], e.object_center_m[2]};
  c.grasp.squeeze_depth_m = e.squeeze_depth_m;

  c.controller = controller_config(e);
  c.tactile_period_cycles = e.tactile_period_cycles;
  c.max_duration_s = e.max_duration_s;
  c.run_on_after_fault_s = e.run_on_after_fault_s;
  return c;
}

}  // namespace handrig::rig_resolve
