#include "handrig/rig_experiment/manipulation_experiment.hpp"

#include "handrig/gfo/solver.hpp"
#include "handrig/rig_support/yaml_reader.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

namespace handrig::rig_experiment {
namespace {

using Reader = rig_support::YamlReader;

std::vector<std::string> algorithm_names() {
  std::vector<std::string> names;
  for (const gfo::Algorithm a : gfo::kAllAlgorithms) names.emplace_back(gfo::to_string(a));
  return names;
}

std::string seconds_text(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", seconds);
  return text;
}

void parse_plant(const Reader& r, const YAML::Node& node, ManipulationExperiment& e) {
  r.only_keys(node, "plant", {"object", "mu", "mu_torsion_m", "ft"});
  if (const YAML::Node object = node["object"]) {
    r.only_keys(object, "plant.object", {"shape", "radius_m", "mass_kg"});
    if (object["shape"]) (void)r.choice(object["shape"], "plant.object.shape", {"sphere"});  // checked: the only shape
    if (object["radius_m"]) e.object_radius_m = r.positive(object["radius_m"], "plant.object.radius_m");
    if (object["mass_kg"]) e.object_mass_kg = r.positive(object["mass_kg"], "plant.object.mass_kg");
  }
  if (node["mu"]) e.plant_mu = r.positive(node["mu"], "plant.mu");
  if (node["mu_torsion_m"]) e.plant_mu_torsion_m = r.non_negative(node["mu_torsion_m"], "plant.mu_torsion_m");
  if (const YAML::Node ft = node["ft"]) {
    r.only_keys(ft, "plant.ft", {"force_noise_n", "torque_noise_n_m", "force_bias_n", "torque_bias_n_m", "seed"});
    ManipulationExperiment::FtError& f = e.plant_ft;
    if (ft["force_noise_n"]) f.force_noise_n = r.non_negative(ft["force_noise_n"], "plant.ft.force_noise_n");
    if (ft["torque_noise_n_m"]) f.torque_noise_n_m = r.non_negative(ft["torque_noise_n_m"], "plant.ft.torque_noise_n_m");
    if (ft["force_bias_n"])
      f.force_bias_n = r.numbers<3>(ft["force_bias_n"], "plant.ft.force_bias_n", "3 numbers (x, y, z) [N], sensor frame");
    if (ft["torque_bias_n_m"]) {
      f.torque_bias_n_m =
          r.numbers<3>(ft["torque_bias_n_m"], "plant.ft.torque_bias_n_m", "3 numbers (x, y, z) [N m], sensor frame");
    }
    if (ft["seed"]) f.seed = r.seed(ft["seed"], "plant.ft.seed");
  }
}

void parse_grasp(const Reader& r, const YAML::Node& node, ManipulationExperiment& e) {
  r.only_keys(node, "grasp", {"object_center_m", "contacts_deg", "squeeze_depth_m"});
  if (node["object_center_m"])
    e.object_center_m = r.numbers<3>(node["object_center_m"], "grasp.object_center_m", "3 numbers (x, y, z) [m]");
  if (const YAML::Node contacts = node["contacts_deg"]) {
    if (!contacts.IsSequence() || contacts.size() != 3)
      r.fail(contacts, "grasp.contacts_deg", "must be a list of 3 contacts [u_o, v_o] [deg], one per finger");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string key = "grasp.contacts_deg[" + std::to_string(i) + "]";
      e.contacts_deg[i] = r.numbers<2>(contacts[i], key, "2 numbers [u_o, v_o] [deg]");
      if (std::abs(e.contacts_deg[i][0]) >= 90.0) r.fail(contacts[i][0], key + "[0]", "must lie strictly between -90 and 90");
    }
  }
  if (node["squeeze_depth_m"])
    e.squeeze_depth_m = r.non_negative(node["squeeze_depth_m"], "grasp.squeeze_depth_m");
}

void parse_controller(const Reader& r, const YAML::Node& node, ManipulationExperiment& e) {
  r.only_keys(node, "controller",
              {"algorithm", "representation", "compliance_m_per_n_s", "mu", "control_period_s", "phases", "motion",
               "command_mode", "heartbeat_timeout_s", "staleness_budget_cycles", "tactile_period_cycles",
               "grasp_lost", "object_mass_kg", "contact_model", "mu_torsion_m"});
  if (node["algorithm"]) e.algorithm = r.choice(node["algorithm"], "controller.algorithm", algorithm_names());
  if (node["representation"])
    e.representation = r.choice(node["representation"], "controller.representation", {"hhm", "bhm"});
  if (node["compliance_m_per_n_s"])
    e.compliance_m_per_n_s = r.positive(node["compliance_m_per_n_s"], "controller.compliance_m_per_n_s");
  if (node["mu"]) e.controller_mu = r.positive(node["mu"], "controller.mu");
  if (node["object_mass_kg"])
    e.controller_object_mass_kg = r.positive(node["object_mass_kg"], "controller.object_mass_kg");
  if (node["contact_model"]) e.contact_model = r.choice(node["contact_model"], "controller.contact_model", {"pcwf", "soft"});
  if (e.contact_model == "soft") {
    if (!node["mu_torsion_m"]) r.fail(node, "controller.mu_torsion_m", "a soft contact model needs it");
    e.controller_mu_torsion_m = r.positive(node["mu_torsion_m"], "controller.mu_torsion_m");
  } else if (node["mu_torsion_m"]) {
    r.fail(node["mu_torsion_m"], "controller.mu_torsion_m", "only the soft contact model has one");
  }
  if (node["control_period_s"]) e.control_period_s = r.positive(node["control_period_s"], "controller.control_period_s");
  if (const YAML::Node phases = node["phases"]) {
    r.only_keys(phases, "controller.phases",
                {"bring_up_timeout_s", "grasp_settle_s", "motion_duration_s", "hold_s", "release_s"});
    if (phases["bring_up_timeout_s"])
      e.bring_up_timeout_s = r.positive(phases["bring_up_timeout_s"], "controller.phases.bring_up_timeout_s");
    if (phases["grasp_settle_s"])
      e.grasp_settle_s = r.non_negative(phases["grasp_settle_s"], "controller.phases.grasp_settle_s");
    if (phases["motion_duration_s"])
      e.motion_duration_s = r.positive(phases["motion_duration_s"], "controller.phases.motion_duration_s");
    if (phases["hold_s"]) e.hold_s = r.non_negative(phases["hold_s"], "controller.phases.hold_s");
    if (phases["release_s"]) e.release_s = r.non_negative(phases["release_s"], "controller.phases.release_s");
  }
  if (const YAML::Node motion = node["motion"]) {
    r.only_keys(motion, "controller.motion", {"twist", "amount", "regrasp"});
    if (motion["twist"]) {
      e.twist = r.numbers<6>(motion["twist"], "controller.motion.twist", "6 numbers (v [m/s], w [rad/s]) in W");
      double norm2 = 0.0;
      for (const double t : e.twist) norm2 += t * t;
      if (std::abs(std::sqrt(norm2) - 1.0) > 1e-9)
        r.fail(motion["twist"], "controller.motion.twist", "must be a unit twist (its norm is 1)");
    }
    if (motion["amount"]) e.amount = r.number(motion["amount"], "controller.motion.amount");
    if (motion["regrasp"]) e.regrasp = r.boolean(motion["regrasp"], "controller.motion.regrasp");
  }
  if (node["command_mode"])
    e.command_mode = r.choice(node["command_mode"], "controller.command_mode", {"position", "velocity"});
  if (node["heartbeat_timeout_s"]) {
    e.heartbeat_timeout_s = r.positive(node["heartbeat_timeout_s"], "controller.heartbeat_timeout_s");
    // CiA 301: a consumer time at or below the producer time calls a device lost between two
    // of its heartbeats.
    if (!(e.heartbeat_timeout_s > kDeviceHeartbeatPeriodS))
      r.fail(node["heartbeat_timeout_s"], "controller.heartbeat_timeout_s",
             "must exceed the devices' heartbeat period, " + seconds_text(kDeviceHeartbeatPeriodS) +
                 " (docs/protocol.md); a few periods are usual (default 0.35 s)");
    if (e.heartbeat_timeout_s > kMaxRunDurationS)
      r.fail(node["heartbeat_timeout_s"], "controller.heartbeat_timeout_s", "must be at most a day");
  }
  if (const YAML::Node budget = node["staleness_budget_cycles"]) {
    // 1000 cycles is a second at 1 kHz, far past the heartbeat consumer's time: beyond it the
    // budget would decide nothing.
    const double cycles = r.number(budget, "controller.staleness_budget_cycles");
    if (!(cycles >= 1.0 && cycles <= 1000.0 && cycles == std::floor(cycles)))
      r.fail(budget, "controller.staleness_budget_cycles", "must be a whole number of cycles from 1 to 1000");
    e.staleness_budget_cycles = static_cast<int>(cycles);
  }
  if (node["tactile_period_cycles"]) {
    e.tactile_period_cycles = r.positive_int(node["tactile_period_cycles"], "controller.tactile_period_cycles");
    if (e.tactile_period_cycles < 5 || e.tactile_period_cycles > 1000)
      r.fail(node["tactile_period_cycles"], "controller.tactile_period_cycles", "must be 5..1000");
  }
  if (const YAML::Node lost = node["grasp_lost"]) {
    r.only_keys(lost, "controller.grasp_lost", {"after_s", "min_normal_force_share", "min_checked_normal_force_n"});
    if (lost["after_s"]) e.grasp_lost_after_s = r.positive(lost["after_s"], "controller.grasp_lost.after_s");
    if (lost["min_normal_force_share"]) {
      e.grasp_lost_min_normal_force_share =
          r.non_negative(lost["min_normal_force_share"], "controller.grasp_lost.min_normal_force_share");
      if (!(e.grasp_lost_min_normal_force_share < 1.0))
        r.fail(lost["min_normal_force_share"], "controller.grasp_lost.min_normal_force_share",
               "must be below 1 (a share of the desired normal force; 0 turns the force evidence off)");
    }
    if (lost["min_checked_normal_force_n"])
      e.grasp_lost_min_checked_normal_force_n =
          r.positive(lost["min_checked_normal_force_n"], "controller.grasp_lost.min_checked_normal_force_n");
    if (e.grasp_lost_after_s > kMaxRunDurationS)
      r.fail(lost["after_s"], "controller.grasp_lost.after_s", "must be at most a day");
  }
  if (e.control_period_s < 1e-6) r.fail(node["control_period_s"], "controller.control_period_s", "must be at least 1 us");
  // The tactile evidence of a lost grasp is "no contact in the newest scan" for after_s in a
  // row: a window shorter than the scan period takes the start (no scan yet, or the first one
  // of the plant before it touched) for a lost grasp, as a longer control period showed (5 ms:
  // grasp_lost at 25 ms).
  const double scan_period_s = e.tactile_period_cycles * e.control_period_s;
  if (!(e.grasp_lost_after_s > scan_period_s)) {
    const YAML::Node at = node["grasp_lost"] && node["grasp_lost"]["after_s"] ? node["grasp_lost"]["after_s"] : node;
    char text[256];
    std::snprintf(text, sizeof text,
                  "must exceed the tactile scan period, tactile_period_cycles x control_period_s = %d x %g s = %g s "
                  "(give a longer after_s or fewer cycles per scan)",
                  e.tactile_period_cycles, e.control_period_s, scan_period_s);
    r.fail(at, "controller.grasp_lost.after_s", text);
  }
}

void parse_faults(const Reader& r, const YAML::Node& node, ManipulationExperiment& e) {
  if (!node.IsSequence()) r.fail(node, "faults", "must be a list");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string key = "faults[" + std::to_string(i) + "]";
    const YAML::Node f = node[i];
    r.only_keys(f, key, {"type", "finger", "at_s", "fraction", "duration_s"});
    ScheduledFault fault;
    if (!f["type"]) r.fail(f, key + ".type", "missing");
    fault.type = r.choice(f["type"], key + ".type", {"ft_lost", "frame_loss"});
    if (!f["finger"]) r.fail(f, key + ".finger", "missing (0, 1 or 2)");
    const double finger = r.number(f["finger"], key + ".finger");
    if (finger != 0.0 && finger != 1.0 && finger != 2.0) r.fail(f["finger"], key + ".finger", "must be 0, 1 or 2");
    fault.finger = static_cast<std::size_t>(finger);
    if (!f["at_s"]) r.fail(f, key + ".at_s", "missing (the controller time of the fault [s])");
    fault.at_s = r.non_negative(f["at_s"], key + ".at_s");
    if (fault.type == "frame_loss") {
      if (!f["fraction"]) r.fail(f, key + ".fraction", "missing (the probability that a frame is lost)");
      fault.fraction = r.positive(f["fraction"], key + ".fraction");
      if (fault.fraction > 1.0) r.fail(f["fraction"], key + ".fraction", "must be at most 1");
      // 0: to the end of the run (docs/experiments.md), as when duration_s is not given.
      if (f["duration_s"]) fault.duration_s = r.non_negative(f["duration_s"], key + ".duration_s");
    } else if (f["fraction"] || f["duration_s"]) {
      r.fail(f["fraction"] ? f["fraction"] : f["duration_s"], key, "fraction and duration_s are frame_loss's");
    }
    if (!e.faults.empty() && fault.at_s < e.faults.back().at_s)
      r.fail(f["at_s"], key + ".at_s", "faults must be listed in time order");
    e.faults.push_back(fault);
  }
}

void parse_bus(const Reader& r, const YAML::Node& node, ManipulationExperiment& e) {
  r.only_keys(node, "bus", {"layout", "interfaces", "wire"});
  if (node["layout"]) e.bus_layout = r.choice(node["layout"], "bus.layout", {"one_bus", "bus_per_finger"});
  const std::size_t wanted = e.bus_layout == "one_bus" ? 1 : 3;
  if (const YAML::Node names = node["interfaces"]) {
    if (!names.IsSequence() || names.size() != wanted)
      r.fail(names, "bus.interfaces", "layout " + e.bus_layout + " needs " + std::to_string(wanted) + " interface(s)");
    for (std::size_t i = 0; i < names.size(); ++i)
      e.bus_interfaces.push_back(r.text(names[i], "bus.interfaces[" + std::to_string(i) + "]"));
  }
  if (const YAML::Node wire = node["wire"]) {
    if (wire.IsScalar()) {
      (void)r.choice(wire, "bus.wire", {"none"});
      e.bus_wire.reset();
    } else {
      r.only_keys(wire, "bus.wire", {"nominal_bit_per_s", "data_bit_per_s"});
      ManipulationExperiment::BusWire w;
      if (wire["nominal_bit_per_s"]) w.nominal_bit_per_s = r.positive(wire["nominal_bit_per_s"], "bus.wire.nominal_bit_per_s");
      if (wire["data_bit_per_s"]) w.data_bit_per_s = r.positive(wire["data_bit_per_s"], "bus.wire.data_bit_per_s");
      if (w.data_bit_per_s < w.nominal_bit_per_s)
        r.fail(wire, "bus.wire.data_bit_per_s", "must not be below nominal_bit_per_s (CAN FD switches up, not down)");
      e.bus_wire = w;
    }
  }
}

void parse_run(const Reader& r, const YAML::Node& node, ManipulationExperiment& e) {
  r.only_keys(node, "run", {"max_duration_s", "run_on_after_fault_s", "record"});
  if (node["record"]) e.record_tables = r.choice(node["record"], "run.record", {"full", "summary"}) == "full";
  if (node["max_duration_s"]) e.max_duration_s = r.positive(node["max_duration_s"], "run.max_duration_s");
  if (node["run_on_after_fault_s"])
    e.run_on_after_fault_s = r.non_negative(node["run_on_after_fault_s"], "run.run_on_after_fault_s");
}


}  // namespace

ManipulationExperiment parse_manipulation(const YAML::Node& root, const std::string& file) {
  const Reader r(file);
  r.only_keys(root, "(top level)",
              {"experiment", "kind", "description", "plant", "grasp", "controller", "faults", "run", "bus", "emulator"});
  ManipulationExperiment e;
  e.source = file;
  if (!root["experiment"]) r.fail(root, "experiment", "missing (the experiment's name)");
  e.name = r.text(root["experiment"], "experiment");
  if (!root["kind"] || r.text(root["kind"], "kind") != "manipulation") r.fail(root, "kind", "must be manipulation");
  if (root["description"]) e.description = r.text(root["description"], "description");
  if (root["plant"]) parse_plant(r, root["plant"], e);
  if (root["grasp"]) parse_grasp(r, root["grasp"], e);
  if (root["controller"]) parse_controller(r, root["controller"], e);
  if (root["faults"]) parse_faults(r, root["faults"], e);
  if (root["run"]) parse_run(r, root["run"], e);
  if (root["bus"]) parse_bus(r, root["bus"], e);
  if (e.max_duration_s == 0.0) {
    e.max_duration_s = e.bring_up_timeout_s + e.grasp_settle_s + e.motion_duration_s + e.hold_s + e.release_s + 1.0;
    if (!(e.max_duration_s <= kMaxRunDurationS))
      r.fail(root["controller"]["phases"], "controller.phases",
             "the phases add up to a run of " + seconds_text(e.max_duration_s) + ", more than the limit of " +
                 seconds_text(kMaxRunDurationS) + " (a day)");
  } else if (!(e.max_duration_s <= kMaxRunDurationS)) {
    r.fail(root["run"]["max_duration_s"], "run.max_duration_s",
           "must be at most " + seconds_text(kMaxRunDurationS) + " (a day)");
  }
  for (std::size_t i = 0; i < e.faults.size(); ++i) {
    if (e.faults[i].at_s >= e.max_duration_s)
      r.fail(root["faults"][i]["at_s"], "faults[" + std::to_string(i) + "].at_s",
             "lies beyond the run's end (run.max_duration_s = " + std::to_string(e.max_duration_s) + " s)");
  }
  return e;
}

std::string resolved_yaml(const ManipulationExperiment& e, const std::string& mode) {
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  std::string comment = "resolved from " + e.source + " by rig run (" + mode + "): every default filled in";
  for (const std::string& set : e.overrides) comment += "\n--set " + set;
  out << YAML::Comment(comment);
  out << YAML::BeginMap;
  out << YAML::Key << "experiment" << YAML::Value << e.name;
  out << YAML::Key << "kind" << YAML::Value << "manipulation";
  out << YAML::Key << "description" << YAML::Value << e.description;
  out << YAML::Key << "mode" << YAML::Value << mode;
  out << YAML::Key << "plant" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "object" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "shape" << YAML::Value
      << "sphere" << YAML::Key << "radius_m" << YAML::Value << e.object_radius_m << YAML::Key << "mass_kg"
      << YAML::Value << e.object_mass_kg << YAML::EndMap;
  out << YAML::Key << "mu" << YAML::Value << e.plant_mu;
  out << YAML::Key << "mu_torsion_m" << YAML::Value << e.plant_mu_torsion_m;
  out << YAML::Key << "ft" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "force_noise_n" << YAML::Value << e.plant_ft.force_noise_n;
  out << YAML::Key << "torque_noise_n_m" << YAML::Value << e.plant_ft.torque_noise_n_m;
  out << YAML::Key << "force_bias_n" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const double v : e.plant_ft.force_bias_n) out << v;
  out << YAML::EndSeq << YAML::Key << "torque_bias_n_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const double v : e.plant_ft.torque_bias_n_m) out << v;
  out << YAML::EndSeq << YAML::Key << "seed" << YAML::Value << e.plant_ft.seed << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "grasp" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "object_center_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const double v : e.object_center_m) out << v;
  out << YAML::EndSeq;
  out << YAML::Key << "contacts_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& c : e.contacts_deg) out << YAML::Flow << YAML::BeginSeq << c[0] << c[1] << YAML::EndSeq;
  out << YAML::EndSeq;
  out << YAML::Key << "squeeze_depth_m" << YAML::Value << e.squeeze_depth_m << YAML::EndMap;
  out << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "algorithm" << YAML::Value << e.algorithm;
  out << YAML::Key << "representation" << YAML::Value << e.representation;
  out << YAML::Key << "compliance_m_per_n_s" << YAML::Value << e.compliance_m_per_n_s;
  out << YAML::Key << "mu" << YAML::Value << e.controller_mu;
  out << YAML::Key << "object_mass_kg" << YAML::Value << e.controller_object_mass_kg.value_or(e.object_mass_kg);
  out << YAML::Key << "contact_model" << YAML::Value << e.contact_model;
  if (e.contact_model == "soft") out << YAML::Key << "mu_torsion_m" << YAML::Value << e.controller_mu_torsion_m;
  out << YAML::Key << "control_period_s" << YAML::Value << e.control_period_s;
  out << YAML::Key << "command_mode" << YAML::Value << e.command_mode;
  out << YAML::Key << "heartbeat_timeout_s" << YAML::Value << e.heartbeat_timeout_s;
  out << YAML::Key << "staleness_budget_cycles" << YAML::Value << e.staleness_budget_cycles;
  out << YAML::Key << "tactile_period_cycles" << YAML::Value << e.tactile_period_cycles;
  out << YAML::Key << "grasp_lost" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "after_s" << YAML::Value << e.grasp_lost_after_s;
  out << YAML::Key << "min_normal_force_share" << YAML::Value << e.grasp_lost_min_normal_force_share;
  out << YAML::Key << "min_checked_normal_force_n" << YAML::Value << e.grasp_lost_min_checked_normal_force_n
      << YAML::EndMap;
  out << YAML::Key << "phases" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "bring_up_timeout_s" << YAML::Value << e.bring_up_timeout_s;
  out << YAML::Key << "grasp_settle_s" << YAML::Value << e.grasp_settle_s;
  out << YAML::Key << "motion_duration_s" << YAML::Value << e.motion_duration_s;
  out << YAML::Key << "hold_s" << YAML::Value << e.hold_s;
  out << YAML::Key << "release_s" << YAML::Value << e.release_s << YAML::EndMap;
  out << YAML::Key << "motion" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "twist" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const double v : e.twist) out << v;
  out << YAML::EndSeq;
  out << YAML::Key << "amount" << YAML::Value << e.amount;
  out << YAML::Key << "regrasp" << YAML::Value << e.regrasp << YAML::EndMap;
  out << YAML::EndMap;
  out << YAML::Key << "faults" << YAML::Value << YAML::BeginSeq;
  for (const ScheduledFault& f : e.faults) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "type" << YAML::Value << f.type << YAML::Key << "finger"
        << YAML::Value << f.finger << YAML::Key << "at_s" << YAML::Value << f.at_s;
    if (f.type == "frame_loss")
      out << YAML::Key << "fraction" << YAML::Value << f.fraction << YAML::Key << "duration_s" << YAML::Value << f.duration_s;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "bus" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "layout" << YAML::Value << e.bus_layout;
  out << YAML::Key << "interfaces" << YAML::Value << YAML::Flow << e.bus_interfaces;
  if (e.bus_wire) {
    out << YAML::Key << "wire" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "nominal_bit_per_s"
        << YAML::Value << e.bus_wire->nominal_bit_per_s << YAML::Key << "data_bit_per_s" << YAML::Value
        << e.bus_wire->data_bit_per_s << YAML::EndMap;
  } else {
    out << YAML::Key << "wire" << YAML::Value << "none";
  }
  out << YAML::EndMap;
  out << YAML::Key << "run" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "max_duration_s" << YAML::Value << e.max_duration_s;
  out << YAML::Key << "run_on_after_fault_s" << YAML::Value << e.run_on_after_fault_s;
  out << YAML::Key << "record" << YAML::Value << (e.record_tables ? "full" : "summary");
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace handrig::rig_experiment
