// The one place the emulator's configuration is read (style: typed structs, one reader).
#include "handrig/rig_emulate/emulate_config.hpp"

#include "handrig/rig_support/yaml_map.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>

namespace handrig::rig_emulate {

using rig_support::YamlMap;
using rig_support::yaml_fail;

namespace {

using emulator::DeviceKind;
using emulator::FaultKind;
using emulator::FaultSpec;

using Map = YamlMap;

[[noreturn]] void fail(const std::string& where, const std::string& what) { yaml_fail(where, what); }

std::uint64_t to_cycles(double seconds, double period_s) {
  return static_cast<std::uint64_t>(std::llround(seconds / period_s));
}

FaultSpec parse_fault(const YAML::Node& node, const std::string& where, double period_s) {
  const Map m{node, where,
              {"device", "kind", "start_s", "start_cycle", "duration_s", "duration_cycles", "cycles", "fraction",
               "mode", "id", "rate", "code", "axis", "joint", "force_n", "torque_n_m", "value"}};
  FaultSpec spec{};
  if (!m.has("device")) fail(m.path("device"), "missing (joint0..2, ft0..2, tactile0..2)");
  const std::string device = m.read<std::string>("device", "");
  if (!emulator::parse_device(device, spec.device)) {
    fail(m.path("device"), "unknown device '" + device + "' (joint0..2, ft0..2, tactile0..2)");
  }
  if (!m.has("kind")) fail(m.path("kind"), "missing");
  const std::string kind = m.read<std::string>("kind", "");
  if (!emulator::parse_fault_kind(kind, spec.kind)) {
    fail(m.path("kind"), "unknown fault kind '" + kind +
                             "' (silent, late, drop, duplicate, corrupt, babble, emcy, stuck, saturate, bias, "
                             "stop_following)");
  }
  if (m.has("start_s") && m.has("start_cycle")) fail(m.path("start_s"), "give start_s or start_cycle, not both");
  if (m.has("duration_s") && m.has("duration_cycles")) {
    fail(m.path("duration_s"), "give duration_s or duration_cycles, not both");
  }
  spec.start_cycle = m.has("start_s") ? to_cycles(m.non_negative("start_s", 0.0), period_s)
                                      : m.read<std::uint64_t>("start_cycle", 0);
  spec.duration_cycles = m.has("duration_s") ? to_cycles(m.non_negative("duration_s", 0.0), period_s)
                                             : m.read<std::uint64_t>("duration_cycles", 0);
  spec.late_cycles = m.read<std::uint32_t>("cycles", spec.late_cycles);
  spec.fraction = m.read<double>("fraction", spec.fraction);
  if (m.has("mode")) {
    const std::string mode = m.read<std::string>("mode", "");
    if (!emulator::parse_corrupt_mode(mode, spec.corrupt_mode)) fail(m.path("mode"), "expected length or payload");
  }
  spec.babble_id = m.read<std::uint32_t>("id", spec.babble_id);
  spec.babble_frames_per_cycle = m.read<std::uint32_t>("rate", spec.babble_frames_per_cycle);
  const std::uint32_t code = m.read<std::uint32_t>("code", 0);
  if (code > 0xFFFF) fail(m.path("code"), "an EMCY code has 16 bits");
  spec.emcy_code = static_cast<std::uint16_t>(code);
  spec.axis = m.read<int>("axis", spec.axis);
  spec.joint = m.read<int>("joint", spec.joint);
  if (m.has("force_n") || m.has("torque_n_m")) {
    if (spec.device.kind != DeviceKind::force_torque) fail(m.path("force_n"), "force_n/torque_n_m are for ft devices");
    const auto f = m.vector<3>("force_n", {});
    const auto t = m.vector<3>("torque_n_m", {});
    spec.values = {f[0], f[1], f[2], t[0], t[1], t[2]};
    spec.values_given = true;
  }
  if (m.has("value")) {
    if (spec.device.kind != DeviceKind::tactile) fail(m.path("value"), "value (taxel counts) is for tactile devices");
    spec.values[0] = m.read<double>("value", 0.0);
    spec.values_given = true;
  }
  if (const char* error = emulator::validate(spec)) fail(where, error);
  return spec;
}

std::size_t wanted_interfaces(const emulator::EmulatorConfig& c) {
  return c.layout == emulator::ChannelLayout::one_bus ? 1 : 3;
}

}  // namespace

EmulateConfig parse_emulate_config(const std::string& yaml_text, const std::string& source,
                                   const std::vector<std::string>& interfaces_override) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument{source + ": not YAML: " + e.what()};
  }
  if (root.IsNull()) root = YAML::Node{YAML::NodeType::Map};
  try {
    EmulateConfig out{};
    emulator::EmulatorConfig& c = out.emulator;
    const Map top{root, "", {"time", "bus", "object", "grasp", "plant", "nodes", "faults"}};

    if (top.has("time")) {
      const Map m{top.get("time"), "time", {"mode", "sync_period_s"}};
      const std::string mode = m.read<std::string>("mode", "lockstep");
      if (mode == "lockstep") {
        c.time_mode = emulator::TimeMode::lockstep;
      } else if (mode == "realtime") {
        c.time_mode = emulator::TimeMode::real_time;
      } else {
        fail(m.path("mode"), "expected lockstep or realtime, got '" + mode + "'");
      }
      c.plant.sync_period_s = m.positive("sync_period_s", c.plant.sync_period_s);
    }
    const double period = c.plant.sync_period_s;

    if (top.has("bus")) {
      const Map m{top.get("bus"), "bus", {"layout", "interfaces"}};
      const std::string layout = m.read<std::string>("layout", "one_bus");
      if (layout == "one_bus") {
        c.layout = emulator::ChannelLayout::one_bus;
      } else if (layout == "bus_per_finger") {
        c.layout = emulator::ChannelLayout::bus_per_finger;
      } else {
        fail(m.path("layout"), "expected one_bus or bus_per_finger, got '" + layout + "'");
      }
      out.interfaces = m.read<std::vector<std::string>>("interfaces", {});
      // The file's list is checked only where it is used: --iface replaces it, however many it has.
      if (interfaces_override.empty() && !out.interfaces.empty() && out.interfaces.size() != wanted_interfaces(c)) {
        fail(m.path("interfaces"),
             "layout " + layout + " needs " + std::to_string(wanted_interfaces(c)) + " interface(s)");
      }
    }
    if (!interfaces_override.empty()) {
      if (interfaces_override.size() != wanted_interfaces(c)) {
        fail("--iface", "given " + std::to_string(interfaces_override.size()) + " time(s); layout " +
                            (c.layout == emulator::ChannelLayout::one_bus ? "one_bus" : "bus_per_finger") +
                            " needs " + std::to_string(wanted_interfaces(c)) + " interface(s)");
      }
      out.interfaces = interfaces_override;
    }

    if (top.has("object")) {
      const Map m{top.get("object"), "object", {"radius_m", "mass_kg", "position_m"}};
      c.plant.world.object_radius_m = m.positive("radius_m", c.plant.world.object_radius_m);
      c.plant.world.object_mass_kg = m.positive("mass_kg", c.plant.world.object_mass_kg);
      const auto p = m.vector<3>("position_m", {c.initial.object_position_m.x(), c.initial.object_position_m.y(),
                                                c.initial.object_position_m.z()});
      c.initial.object_position_m = kinematics::Vec3{p[0], p[1], p[2]};
    }

    if (top.has("grasp")) {
      const Map m{top.get("grasp"), "grasp", {"depth_m", "sites", "joint_positions_rad"}};
      c.initial.depth_m = m.read<double>("depth_m", c.initial.depth_m);
      if (!std::isfinite(c.initial.depth_m)) fail(m.path("depth_m"), "not a finite number");
      if (m.has("sites") && m.has("joint_positions_rad")) {
        fail(m.path("joint_positions_rad"), "give sites or joint_positions_rad, not both");
      }
      if (m.has("sites")) {
        const YAML::Node sites = m.get("sites");
        if (!sites.IsSequence() || sites.size() != 3) fail(m.path("sites"), "expected a list of 3 sites");
        for (std::size_t f = 0; f < 3; ++f) {
          const Map s{sites[f], m.path("sites") + "[" + std::to_string(f) + "]", {"longitude_rad", "latitude_rad"}};
          c.initial.sites[f].longitude_rad = s.read<double>("longitude_rad", 0.0);
          c.initial.sites[f].latitude_rad = s.read<double>("latitude_rad", 0.0);
        }
      }
      if (m.has("joint_positions_rad")) {
        const YAML::Node q = m.get("joint_positions_rad");
        if (!q.IsSequence() || q.size() != 3) fail(m.path("joint_positions_rad"), "expected 3 lists of 6 angles");
        for (std::size_t f = 0; f < 3; ++f) {
          const std::string where = m.path("joint_positions_rad") + "[" + std::to_string(f) + "]";
          if (!q[f].IsSequence() || q[f].size() != 6) fail(where, "expected 6 angles");
          for (std::size_t j = 0; j < 6; ++j) {
            try {
              c.initial.joint_positions_rad[f](static_cast<int>(j)) = q[f][j].as<double>();
            } catch (const YAML::Exception&) {
              fail(where + "[" + std::to_string(j) + "]", "not a number");
            }
          }
        }
        c.initial.use_joint_positions = true;
      }
    }

    if (top.has("plant")) {
      const Map m{top.get("plant"), "plant",
                  {"substeps", "friction_coefficient", "contact_stiffness_n_per_m", "contact_damping_n_s_per_m",
                   "tactile", "ft_seed", "ft_force_noise_n", "ft_torque_noise_n_m", "ft_bias", "contact_loads_joints",
                   "torsion_friction_m"}};
      c.plant.world.substeps = m.read<int>("substeps", c.plant.world.substeps);
      if (c.plant.world.substeps < 1) fail(m.path("substeps"), "must be at least 1");
      c.plant.world.surface.friction_coefficient =
          m.non_negative("friction_coefficient", c.plant.world.surface.friction_coefficient);
      c.plant.world.surface.stiffness_n_per_m =
          m.positive("contact_stiffness_n_per_m", c.plant.world.surface.stiffness_n_per_m);
      c.plant.world.surface.damping_n_s_per_m =
          m.non_negative("contact_damping_n_s_per_m", c.plant.world.surface.damping_n_s_per_m);
      c.plant.world.surface.torsion_friction_m =
          m.non_negative("torsion_friction_m", c.plant.world.surface.torsion_friction_m);
      c.plant.sample_tactile = m.read<bool>("tactile", c.plant.sample_tactile);
      c.plant.ft.seed = m.read<std::uint64_t>("ft_seed", c.plant.ft.seed);
      c.plant.ft.force_noise_stddev_n = m.non_negative("ft_force_noise_n", c.plant.ft.force_noise_stddev_n);
      c.plant.ft.torque_noise_stddev_n_m = m.non_negative("ft_torque_noise_n_m", c.plant.ft.torque_noise_stddev_n_m);
      if (m.has("ft_bias")) {
        const std::vector<double> bias = m.vector("ft_bias", 6);  // (f [N], tau [N m]), sensor frame
        for (int i = 0; i < 6; ++i) c.plant.ft.bias(i) = bias[static_cast<std::size_t>(i)];
      }
      c.plant.contact_loads_joints = m.read<bool>("contact_loads_joints", c.plant.contact_loads_joints);
    }

    if (top.has("nodes")) {
      const Map m{top.get("nodes"), "nodes",
                  {"heartbeat_period_s", "master_heartbeat_timeout_s", "sync_counter_overflow",
                   "following_error_window_rad", "rpdo_timeout_cycles", "tactile_period_cycles", "identities"}};
      auto us = [](double s) { return std::chrono::microseconds{std::llround(s * 1e6)}; };
      // Objects 0x1017 and 0x1016 hold whole milliseconds.
      auto whole_ms = [&](const char* key, std::chrono::microseconds t) {
        if (t.count() % 1000 != 0 || t > std::chrono::milliseconds{0xFFFF}) {
          fail(m.path(key), "must be a whole number of milliseconds up to 65.535 s (CANopen objects 0x1016/0x1017)");
        }
        return t;
      };
      c.nodes.heartbeat_period = whole_ms("heartbeat_period_s", us(m.positive("heartbeat_period_s", 0.1)));
      c.nodes.master_heartbeat_timeout =
          whole_ms("master_heartbeat_timeout_s", us(m.non_negative("master_heartbeat_timeout_s", 0.15)));
      const int overflow = m.read<int>("sync_counter_overflow", c.nodes.sync_counter_overflow);
      if (overflow < 2 || overflow > 240) fail(m.path("sync_counter_overflow"), "must be 2..240");
      c.nodes.sync_counter_overflow = static_cast<std::uint8_t>(overflow);
      c.nodes.following_error_window_rad = m.positive("following_error_window_rad", c.nodes.following_error_window_rad);
      const int rpdo = m.read<int>("rpdo_timeout_cycles", c.nodes.rpdo_timeout_cycles);
      if (rpdo < 1 || rpdo > 255) fail(m.path("rpdo_timeout_cycles"), "must be 1..255");
      c.nodes.rpdo_timeout_cycles = static_cast<std::uint8_t>(rpdo);
      const int tactile = m.read<int>("tactile_period_cycles", c.nodes.tactile_period_sync_cycles);
      if (tactile < 5 || tactile > 1000) {
        fail(m.path("tactile_period_cycles"), "must be 5 (a scan's frames) .. 1000 (object 0x2200)");
      }
      c.nodes.tactile_period_sync_cycles = static_cast<std::uint16_t>(tactile);
      if (m.has("identities")) {
        // Devices that say they are another device (0x1018): what the master's boot-up refuses.
        const YAML::Node list = m.get("identities");
        if (!list.IsSequence()) fail(m.path("identities"), "expected a list");
        for (std::size_t i = 0; i < list.size(); ++i) {
          const Map e{list[i], m.path("identities") + "[" + std::to_string(i) + "]",
                      {"device", "vendor_id", "product_code", "revision_number", "serial_number"}};
          if (!e.has("device")) fail(e.path("device"), "missing (joint0..2, ft0..2, tactile0..2)");
          const std::string name = e.read<std::string>("device", "");
          emulator::DeviceRef device{};
          if (!emulator::parse_device(name, device)) {
            fail(e.path("device"), "unknown device '" + name + "' (joint0..2, ft0..2, tactile0..2)");
          }
          for (const auto& [other, identity] : c.nodes.identities) {
            if (other == device) fail(e.path("device"), "'" + name + "' given twice");
          }
          if (!e.has("product_code")) fail(e.path("product_code"), "missing");
          canopen::DeviceIdentity identity{};
          identity.vendor_id = e.read<std::uint32_t>("vendor_id", canopen::kHandrigVendorId);
          identity.product_code = e.read<std::uint32_t>("product_code", 0);
          identity.revision_number = e.read<std::uint32_t>("revision_number", canopen::kHandrigRevision);
          identity.serial_number = e.read<std::uint32_t>("serial_number", 0);
          c.nodes.identities.emplace_back(device, identity);
        }
      }
    }

    if (top.has("faults")) {
      const Map m{top.get("faults"), "faults", {"seed", "schedule"}};
      c.fault_seed = m.read<std::uint64_t>("seed", c.fault_seed);
      if (m.has("schedule")) {
        const YAML::Node list = m.get("schedule");
        if (!list.IsSequence()) fail(m.path("schedule"), "expected a list");
        if (list.size() > emulator::kMaxFaults) {
          fail(m.path("schedule"), "at most " + std::to_string(emulator::kMaxFaults) + " faults");
        }
        for (std::size_t i = 0; i < list.size(); ++i) {
          c.faults.push_back(parse_fault(list[i], m.path("schedule") + "[" + std::to_string(i) + "]", period));
        }
      }
    }
    return out;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument{source + ": " + e.what()};
  }
}

EmulateConfig load_emulate_config(const std::filesystem::path& path,
                                  const std::vector<std::string>& interfaces_override) {
  std::ifstream in{path};
  if (!in) throw std::invalid_argument{path.string() + ": cannot be read"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_emulate_config(text.str(), path.string(), interfaces_override);
}

}  // namespace handrig::rig_emulate
