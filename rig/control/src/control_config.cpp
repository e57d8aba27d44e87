// The controller node's configuration from a manipulation experiment, as rig/experiment reads it
// (one reader for `rig run` and `rig control`).
#include "handrig/rig/control_config.hpp"

#include "handrig/rig/yaml_reader.hpp"
#include "handrig/rig_experiment/manipulation_experiment.hpp"
#include "handrig/rig_loop/in_process.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace handrig::rig {

ControlConfig control_config(const rig_experiment::ManipulationExperiment& e) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  ControlConfig out{};
  out.experiment = e.name;
  controller_node::ControllerNodeConfig& node = out.node;
  control::GraspControllerConfig& c = node.controller;

  // The object as the controller models it (the plant's friction is the emulator's).
  c.manipulation.object_radius_m = e.object_radius_m;
  c.object_mass_kg = e.object_mass_kg;
  out.object_position_m = kin::Vec3{e.object_center_m[0], e.object_center_m[1], e.object_center_m[2]};
  std::array<manip::Vec2, control::kFingers> contacts{};
  for (std::size_t i = 0; i < control::kFingers; ++i)
    contacts[i] = manip::Vec2{e.contacts_deg[i][0] * kDeg, e.contacts_deg[i][1] * kDeg};
  out.initial_contacts_rad = rig_loop::nearest_finger_grasp(c.geometry, contacts).alpha_o;
  c.motion.object_start_w.rotation = kin::Mat3::Identity();
  c.motion.object_start_w.translation = out.object_position_m;

  c.solver.algorithm = *gfo::algorithm_from_string(e.algorithm);  // a name the reader checked
  c.representation = e.representation == "bhm" ? gfo::Representation::BHM : gfo::Representation::HHM;
  manip::ComplianceMatrix compliance{manip::ComplianceMatrix::Zero()};
  compliance.topLeftCorner<3, 3>() = e.compliance_m_per_n_s * kin::Mat3::Identity();
  c.manipulation.compliance = {compliance, compliance, compliance};
  c.friction_mu = e.controller_mu;
  node.period = std::chrono::microseconds{std::llround(e.control_period_s * 1e6)};
  control::SupervisorConfig& s = c.supervisor;
  s.bring_up_timeout_s = e.bring_up_timeout_s;
  s.grasp_settle_s = e.grasp_settle_s;
  s.motion_duration_s = e.motion_duration_s;
  s.hold_s = e.hold_s;
  s.release_s = e.release_s;
  for (int i = 0; i < 6; ++i) c.motion.unit_twist_w(i) = e.twist[static_cast<std::size_t>(i)];
  c.motion.amount = e.amount;
  c.motion.regrasp = e.regrasp;
  c.manipulation.command_mode =
      e.command_mode == "velocity" ? manip::CommandMode::Velocity : manip::CommandMode::Position;
  node.heartbeat_timeout = std::chrono::microseconds{std::llround(e.heartbeat_timeout_s * 1e6)};
  node.tactile_period_sync_cycles = static_cast<std::uint16_t>(e.tactile_period_cycles);

  out.max_duration_s = e.max_duration_s;
  out.run_on_after_fault_s = e.run_on_after_fault_s;
  node.layout = e.bus_layout == "bus_per_finger" ? controller_node::BusLayout::bus_per_finger
                                                 : controller_node::BusLayout::one_bus;
  out.interfaces = e.bus_interfaces;
  return out;
}

ControlConfig parse_control_config(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& error) {
    throw ConfigError{source + ": line " + std::to_string(error.mark.line + 1) + ": not valid YAML: " + error.msg};
  }
  return control_config(rig_experiment::parse_manipulation(root, source));
}

ControlConfig load_control_config(const std::filesystem::path& path) {
  std::ifstream in{path};
  if (!in) throw ConfigError{path.string() + ": cannot read it"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_control_config(text.str(), path.string());
}

}  // namespace handrig::rig
