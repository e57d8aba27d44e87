// The one place a manipulation experiment is read for the controller (style: typed structs, one
// reader).
#include "handrig/rig/control_config.hpp"

#include "handrig/rig/yaml_map.hpp"
#include "handrig/rig_loop/in_process.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace handrig::rig {

namespace {

using Map = YamlMap;

[[noreturn]] void fail(const std::string& where, const std::string& what) { yaml_fail(where, what); }

std::array<manip::Vec2, control::kFingers> contacts_deg(const Map& m, const char* key) {
  const YAML::Node v = m.get(key);
  if (!v.IsSequence() || v.size() != control::kFingers) fail(m.path(key), "expected 3 contacts [u_deg, v_deg]");
  std::array<manip::Vec2, control::kFingers> out{};
  for (std::size_t i = 0; i < control::kFingers; ++i) {
    const std::vector<double> uv = m.numbers(v[i], m.path(key) + "[" + std::to_string(i) + "]", 2);
    out[i] = manip::Vec2{uv[0] * std::numbers::pi / 180.0, uv[1] * std::numbers::pi / 180.0};
  }
  return out;
}

}  // namespace

ControlConfig parse_control_config(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument{source + ": not YAML: " + e.what()};
  }
  try {
    constexpr double kDeg = std::numbers::pi / 180.0;
    ControlConfig out{};
    // The experiment schema of docs/experiments.md (rig/run reads it too): `faults` and `emulator`
    // are the emulator's; `controller` keys beyond the in-process run's are rig control's own.
    const Map top{root, "",
                  {"experiment", "kind", "description", "plant", "grasp", "controller", "faults", "run", "bus",
                   "emulator"}};
    out.experiment = top.read<std::string>("experiment", "");
    if (out.experiment.empty()) fail("experiment", "missing (the experiment's name)");
    const std::string kind = top.read<std::string>("kind", "");
    if (kind != "manipulation") fail("kind", "rig control runs manipulation experiments, got '" + kind + "'");

    controller_node::ControllerNodeConfig& node = out.node;
    control::GraspControllerConfig& c = node.controller;
    manip::ComplianceMatrix compliance{manip::ComplianceMatrix::Zero()};
    compliance.topLeftCorner<3, 3>() = 0.001 * kin::Mat3::Identity();  // the paper's C_i

    if (top.has("plant")) {
      // The object as the controller models it (the plant's friction is the emulator's).
      const Map p{top.get("plant"), "plant", {"object", "mu"}};
      if (p.has("object")) {
        const Map o{p.get("object"), p.path("object"), {"shape", "radius_m", "mass_kg"}};
        const std::string shape = o.read<std::string>("shape", "sphere");
        if (shape != "sphere") fail(o.path("shape"), "only sphere is supported, got '" + shape + "'");
        c.manipulation.object_radius_m = o.positive("radius_m", c.manipulation.object_radius_m);
        c.object_mass_kg = o.positive("mass_kg", c.object_mass_kg);
      }
    }

    std::array<manip::Vec2, control::kFingers> paper{manip::Vec2{0.0, 151.8 * kDeg}, manip::Vec2{0.0, -94.5 * kDeg},
                                                     manip::Vec2{0.0, 34.5 * kDeg}};
    if (top.has("grasp")) {
      const Map g{top.get("grasp"), "grasp", {"object_center_m", "contacts_deg", "squeeze_depth_m"}};
      if (g.has("object_center_m")) {
        const std::vector<double> p = g.vector("object_center_m", 3);
        out.object_position_m = kin::Vec3{p[0], p[1], p[2]};
      }
      if (g.has("contacts_deg")) paper = contacts_deg(g, "contacts_deg");
      if (g.has("squeeze_depth_m")) (void)g.read<double>("squeeze_depth_m", 0.0);  // the emulator's
    }
    out.initial_contacts_rad = rig_loop::nearest_finger_grasp(c.geometry, paper).alpha_o;
    c.motion.object_start_w.rotation = kin::Mat3::Identity();
    c.motion.object_start_w.translation = out.object_position_m;

    if (top.has("controller")) {
      const Map k{top.get("controller"), "controller",
                  {"algorithm", "representation", "compliance_m_per_n_s", "mu", "control_period_s", "phases", "motion",
                   "command_mode", "heartbeat_timeout_s", "tactile_period_cycles"}};
      if (k.has("algorithm")) {
        const std::string name = k.read<std::string>("algorithm", "");
        const auto algorithm = gfo::algorithm_from_string(name);
        if (!algorithm) fail(k.path("algorithm"), "unknown algorithm '" + name + "'");
        c.solver.algorithm = *algorithm;
      }
      const std::string representation = k.read<std::string>("representation", "hhm");
      if (representation != "hhm" && representation != "bhm") fail(k.path("representation"), "expected hhm or bhm");
      c.representation = representation == "bhm" ? gfo::Representation::BHM : gfo::Representation::HHM;
      compliance.topLeftCorner<3, 3>() = k.positive("compliance_m_per_n_s", 0.001) * kin::Mat3::Identity();
      c.friction_mu = k.positive("mu", c.friction_mu);
      const double period_s = k.positive("control_period_s", 0.001);
      node.period = std::chrono::microseconds{std::llround(period_s * 1e6)};
      if (node.period.count() <= 0) fail(k.path("control_period_s"), "must be at least 1 us");
      if (k.has("phases")) {
        const Map ph{k.get("phases"), k.path("phases"),
                     {"bring_up_timeout_s", "grasp_settle_s", "motion_duration_s", "hold_s", "release_s"}};
        control::SupervisorConfig& s = c.supervisor;
        s.bring_up_timeout_s = ph.positive("bring_up_timeout_s", s.bring_up_timeout_s);
        s.grasp_settle_s = ph.non_negative("grasp_settle_s", s.grasp_settle_s);
        s.motion_duration_s = ph.positive("motion_duration_s", s.motion_duration_s);
        s.hold_s = ph.non_negative("hold_s", s.hold_s);
        s.release_s = ph.non_negative("release_s", s.release_s);
      }
      if (k.has("motion")) {
        const Map mo{k.get("motion"), k.path("motion"), {"twist", "amount", "regrasp"}};
        if (mo.has("twist")) {
          const std::vector<double> t = mo.vector("twist", 6);
          for (int i = 0; i < 6; ++i) c.motion.unit_twist_w(i) = t[static_cast<std::size_t>(i)];
          if (std::abs(c.motion.unit_twist_w.norm() - 1.0) > 1e-9) fail(mo.path("twist"), "must be a unit twist");
        }
        c.motion.amount = mo.read<double>("amount", c.motion.amount);
        if (!std::isfinite(c.motion.amount)) fail(mo.path("amount"), "not a finite number");
        c.motion.regrasp = mo.read<bool>("regrasp", c.motion.regrasp);
      }
      const std::string mode = k.read<std::string>("command_mode", "position");
      if (mode == "position") {
        c.manipulation.command_mode = manip::CommandMode::Position;
      } else if (mode == "velocity") {
        c.manipulation.command_mode = manip::CommandMode::Velocity;
      } else {
        fail(k.path("command_mode"), "expected position or velocity, got '" + mode + "'");
      }
      const double hb = k.positive("heartbeat_timeout_s", 0.15);
      node.heartbeat_timeout = std::chrono::microseconds{std::llround(hb * 1e6)};
      const int tactile = k.read<int>("tactile_period_cycles", node.tactile_period_sync_cycles);
      if (tactile < 5 || tactile > 1000) fail(k.path("tactile_period_cycles"), "must be 5..1000");
      node.tactile_period_sync_cycles = static_cast<std::uint16_t>(tactile);
    }
    c.manipulation.compliance = {compliance, compliance, compliance};

    const control::SupervisorConfig& s = c.supervisor;
    out.max_duration_s = s.bring_up_timeout_s + s.grasp_settle_s + s.motion_duration_s + s.hold_s + s.release_s + 1.0;
    if (top.has("run")) {
      const Map r{top.get("run"), "run", {"max_duration_s", "run_on_after_fault_s"}};
      out.max_duration_s = r.positive("max_duration_s", out.max_duration_s);
      out.run_on_after_fault_s = r.non_negative("run_on_after_fault_s", out.run_on_after_fault_s);
    }

    if (top.has("bus")) {
      const Map b{top.get("bus"), "bus", {"layout", "interfaces"}};
      const std::string layout = b.read<std::string>("layout", "one_bus");
      if (layout == "one_bus") {
        node.layout = controller_node::BusLayout::one_bus;
      } else if (layout == "bus_per_finger") {
        node.layout = controller_node::BusLayout::bus_per_finger;
      } else {
        fail(b.path("layout"), "expected one_bus or bus_per_finger, got '" + layout + "'");
      }
      out.interfaces = b.read<std::vector<std::string>>("interfaces", {});
      const std::size_t wanted = node.layout == controller_node::BusLayout::one_bus ? 1 : 3;
      if (!out.interfaces.empty() && out.interfaces.size() != wanted)
        fail(b.path("interfaces"), "layout " + layout + " needs " + std::to_string(wanted) + " interface(s)");
    }
    return out;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument{source + ": " + e.what()};
  }
}

ControlConfig load_control_config(const std::filesystem::path& path) {
  std::ifstream in{path};
  if (!in) throw std::invalid_argument{path.string() + ": cannot read it"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_control_config(text.str(), path.string());
}

}  // namespace handrig::rig
