#pragma once
// The configuration of `rig control`: a manipulation experiment (rig/experiments/paper-lift.yaml,
// paper-regrasp.yaml), read by rig/experiment (the reader `rig run` uses too) and turned into the
// controller's and the bus hand's typed structs (docs/controller.md "rig control"). Every error names the
// file, the key as a path from the document's root, and its line
// ("lift.yaml: controller.phases.hold_s (line 31): must be >= 0").

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "handrig/bus_hand/bus_hand.hpp"
#include "handrig/rig_experiment/manipulation_experiment.hpp"

namespace handrig::rig_control {

struct ControlConfig {
  std::string experiment{};
  /// The controller, every field resolved (geometry, object, motion, supervisor), and set for
  /// the bus (bus_hand::controller_config_on_bus: the bus's tactile scale, the period).
  grasp_controller::GraspControllerConfig controller{};
  /// The hand on the bus: layout, SYNC period, heartbeat and tactile schedules.
  bus_hand::BusHandConfig hand{};
  /// SocketCAN interfaces from manipulation.bus.interfaces; `--iface` overrides.
  std::vector<std::string> interfaces{};
  /// The object's centre at the start, in W [m] (the controller's initial estimate).
  kinematics::Vec3 object_position_m{0.0, 0.0, 0.40};
  /// Where finger f touches the object at the start, (u_o, v_o) [rad], each contact of
  /// initial_contacts_deg given to the finger whose base is nearest in longitude (as
  /// rig_loop::paper_initial_grasp): what the emulator must be configured with.
  std::array<manipulation::Vec2, grasp_controller::kFingers> initial_contacts_rad{};
  /// In fault, keep running this long [s] to show the reaction, then stop.
  double run_on_after_fault_s{1.0};
  /// The whole run's length if nothing ends it earlier [s] (run.max_duration_s: by default
  /// bring-up timeout + settle + motion + hold + release + 1 s).
  double max_duration_s{0.0};
};

/// The controller's side of an experiment (the plant's is the emulator's).
ControlConfig control_config(const rig_experiment::ManipulationExperiment& experiment);
/// Parses an experiment document of kind manipulation. Throws rig_support::ConfigError (a
/// std::invalid_argument) naming the key at fault; `source` (a file name) prefixes the message.
ControlConfig parse_control_config(const std::string& yaml_text, const std::string& source = "experiment");
/// Reads and parses a file; throws std::invalid_argument (also if it cannot be read).
ControlConfig load_control_config(const std::filesystem::path& path);

}  // namespace handrig::rig_control
