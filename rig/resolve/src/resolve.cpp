#include "handrig/rig_resolve/resolve.hpp"

#include "handrig/canopen/tactile.hpp"
#include "handrig/gfo/solver.hpp"

#include <yaml-cpp/yaml.h>

#include <numbers>

namespace handrig::rig_resolve {

using rig_experiment::ManipulationExperiment;

grasp_controller::GraspControllerConfig controller_config(const ManipulationExperiment& e) {
  grasp_controller::GraspControllerConfig k{};
  k.solver.algorithm = *gfo::algorithm_from_string(e.algorithm);  // a name the reader checked
  k.representation = e.representation == "bhm" ? gfo::Representation::bhm : gfo::Representation::hhm;
  k.friction_mu = e.controller_mu;
  if (e.contact_model == "soft") {
    k.manipulation.contact_kinds.fill(manipulation::ContactKind::soft_finger);
    k.torsion_mu_m = e.controller_mu_torsion_m;
  }
  manipulation::ComplianceMatrix compliance{manipulation::ComplianceMatrix::Zero()};
  compliance.topLeftCorner<3, 3>() = e.compliance_m_per_n_s * kinematics::Mat3::Identity();
  k.manipulation.compliance = {compliance, compliance, compliance};
  k.manipulation.object_radius_m = e.object_radius_m;
  k.object_mass_kg = e.controller_object_mass_kg.value_or(e.object_mass_kg);
  k.supervisor.bring_up_timeout_s = e.bring_up_timeout_s;
  k.supervisor.grasp_settle_s = e.grasp_settle_s;
  k.supervisor.motion_duration_s = e.motion_duration_s;
  k.supervisor.hold_s = e.hold_s;
  k.supervisor.release_s = e.release_s;
  k.supervisor.grasp_lost_after_s = e.grasp_lost_after_s;
  k.grasp_loss.min_normal_force_share = e.grasp_lost_min_normal_force_share;
  k.grasp_loss.min_checked_normal_force_n = e.grasp_lost_min_checked_normal_force_n;
  k.motion.object_start_w.rotation = kinematics::Mat3::Identity();
  k.motion.object_start_w.translation = kinematics::Vec3{e.object_center_m[0], e.object_center_m[1], e.object_center_m[2]};
  for (int j = 0; j < 6; ++j) k.motion.unit_twist_w(j) = e.twist[static_cast<std::size_t>(j)];
  k.motion.amount = e.amount;
  k.motion.regrasp = e.regrasp;
  k.manipulation.command_mode =
      e.command_mode == "velocity" ? manipulation::CommandMode::velocity : manipulation::CommandMode::position;
  return k;
}

std::array<manipulation::Vec2, hand_description::kFingers> initial_contacts_rad(const ManipulationExperiment& e,
                                                             const hand_description::HandGeometry& geometry) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  std::array<manipulation::Vec2, hand_description::kFingers> contacts{};
  for (std::size_t i = 0; i < hand_description::kFingers; ++i)
    contacts[i] = manipulation::Vec2{e.contacts_deg[i][0] * kDeg, e.contacts_deg[i][1] * kDeg};
  return rig_loop::nearest_finger_grasp(geometry, contacts).alpha_o;
}

TactileScale bus_tactile_scale() noexcept {
  return TactileScale{.bits = 8, .pascal_per_count = canopen::kTactilePressureKpaPerCount * 1e3};
}

rig_loop::InProcessConfig in_process_config(const ManipulationExperiment& e) {
  rig_loop::InProcessConfig c{};
  c.plant.sync_period_s = e.control_period_s;
  c.plant.world.object_radius_m = e.object_radius_m;
  c.plant.world.object_mass_kg = e.object_mass_kg;
  c.plant.world.surface.friction_coefficient = e.plant_mu;
  c.plant.world.surface.torsion_friction_m = e.plant_mu_torsion_m;
  c.plant.ft.force_noise_stddev_n = e.plant_ft.force_noise_n;
  c.plant.ft.torque_noise_stddev_n_m = e.plant_ft.torque_noise_n_m;
  for (int i = 0; i < 3; ++i) {
    c.plant.ft.bias(i) = e.plant_ft.force_bias_n[static_cast<std::size_t>(i)];
    c.plant.ft.bias(3 + i) = e.plant_ft.torque_bias_n_m[static_cast<std::size_t>(i)];
  }
  c.plant.ft.seed = e.plant_ft.seed;
  // The plant's tactile array produces the bus's codes.
  const TactileScale tactile = bus_tactile_scale();
  c.plant.tactile.bits = tactile.bits;
  c.plant.tactile.full_scale_pressure_pa = tactile.full_scale_pressure_pa();

  c.grasp.alpha_o = initial_contacts_rad(e, c.plant.geometry);
  c.grasp.object_center_w_m = kinematics::Vec3{e.object_center_m[0], e.object_center_m[1], e.object_center_m[2]};
  c.grasp.squeeze_depth_m = e.squeeze_depth_m;

  c.controller = controller_config(e);
  // The controller models the plant it runs (InProcessRun refuses a config that does not).
  c.controller.geometry = c.plant.geometry;
  c.controller.manipulation.fingertip_radius_m = c.plant.world.fingertip_radius_m;
  c.controller.gravity_m_s2 = c.plant.world.gravity_m_per_s2;
  c.controller.manipulation.joints.cycle_s = c.plant.sync_period_s;
  c.controller.manipulation.tactile.pascal_per_count = tactile.pascal_per_count;
  c.tactile_period_cycles = e.tactile_period_cycles;
  c.max_duration_s = e.max_duration_s;
  c.run_on_after_fault_s = e.run_on_after_fault_s;
  return c;
}

EmulatorDescription emulator_description(const ManipulationExperiment& e, const std::vector<std::string>& interfaces,
                                         bool lockstep) {
  const rig_loop::InProcessConfig start = in_process_config(e);
  EmulatorDescription d{};
  d.source = e.source;
  d.lockstep = lockstep;
  d.sync_period_s = start.plant.sync_period_s;
  d.bus_layout = e.bus_layout;
  d.interfaces = interfaces;
  d.object_radius_m = start.plant.world.object_radius_m;
  d.object_mass_kg = start.plant.world.object_mass_kg;
  d.object_position_m = start.grasp.object_center_w_m;
  d.squeeze_depth_m = start.grasp.squeeze_depth_m;
  for (std::size_t i = 0; i < hand_description::kFingers; ++i)
    d.sites[i] = hand_description::object_chart_site(start.grasp.alpha_o[i](0), start.grasp.alpha_o[i](1));
  d.friction_coefficient = start.plant.world.surface.friction_coefficient;
  d.ft = start.plant.ft;
  d.torsion_friction_m = start.plant.world.surface.torsion_friction_m;
  d.tactile_period_cycles = start.tactile_period_cycles;
  for (std::size_t i = 0; i < e.faults.size(); ++i) {
    const rig_experiment::ScheduledFault& f = e.faults[i];
    const std::string finger = std::to_string(f.finger);
    if (f.type == "ft_lost") {
      d.faults.push_back({.device = "ft" + finger, .kind = "silent", .start_s = f.at_s, .experiment_fault = i});
      continue;
    }
    for (const char* device : {"joint", "ft", "tactile"}) {
      d.faults.push_back({.device = device + finger,
                          .kind = "drop",
                          .start_s = f.at_s,
                          .fraction = f.fraction,
                          .duration_s = f.duration_s,
                          .experiment_fault = i});
    }
  }
  return d;
}

std::string emulator_yaml(const EmulatorDescription& d) {
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << YAML::Comment("rig emulate's configuration, derived by rig run from " + d.source);
  out << YAML::BeginMap;
  out << YAML::Key << "time" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "mode" << YAML::Value
      << (d.lockstep ? "lockstep" : "realtime") << YAML::Key << "sync_period_s" << YAML::Value << d.sync_period_s
      << YAML::EndMap;
  out << YAML::Key << "bus" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "layout" << YAML::Value
      << d.bus_layout << YAML::Key << "interfaces" << YAML::Value << YAML::Flow << d.interfaces << YAML::EndMap;
  out << YAML::Key << "object" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "radius_m" << YAML::Value << d.object_radius_m << YAML::Key << "mass_kg" << YAML::Value
      << d.object_mass_kg << YAML::Key << "position_m" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << d.object_position_m.x() << d.object_position_m.y() << d.object_position_m.z() << YAML::EndSeq
      << YAML::EndMap;
  out << YAML::Key << "grasp" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "depth_m" << YAML::Value << d.squeeze_depth_m;
  out << YAML::Key << "sites" << YAML::Value << YAML::BeginSeq;
  for (const hand_description::ContactSite& site : d.sites) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "longitude_rad" << YAML::Value << site.longitude_rad
        << YAML::Key << "latitude_rad" << YAML::Value << site.latitude_rad << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "plant" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "friction_coefficient"
      << YAML::Value << d.friction_coefficient;
  out << YAML::Key << "torsion_friction_m" << YAML::Value << d.torsion_friction_m;
  out << YAML::Key << "ft_seed" << YAML::Value << d.ft.seed << YAML::Key << "ft_force_noise_n" << YAML::Value
      << d.ft.force_noise_stddev_n << YAML::Key << "ft_torque_noise_n_m" << YAML::Value << d.ft.torque_noise_stddev_n_m;
  out << YAML::Key << "ft_bias" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 6; ++i) out << d.ft.bias(i);
  out << YAML::EndSeq << YAML::EndMap;
  // The scan schedule the controller's proxies expect (ControlConfig's tactile period).
  out << YAML::Key << "nodes" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "tactile_period_cycles"
      << YAML::Value << d.tactile_period_cycles << YAML::EndMap;
  out << YAML::Key << "faults" << YAML::Value << YAML::BeginMap << YAML::Key << "schedule" << YAML::Value
      << YAML::BeginSeq;
  for (const EmulatorFault& f : d.faults) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "device" << YAML::Value << f.device << YAML::Key << "kind"
        << YAML::Value << f.kind;
    if (f.kind == "drop") out << YAML::Key << "fraction" << YAML::Value << f.fraction;
    out << YAML::Key << "start_s" << YAML::Value << f.start_s;
    if (f.duration_s > 0.0) out << YAML::Key << "duration_s" << YAML::Value << f.duration_s;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace handrig::rig_resolve
