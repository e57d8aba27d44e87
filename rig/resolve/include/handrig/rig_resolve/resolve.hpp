#pragma once
// A manipulation experiment resolved into the configurations of what runs it. Every setting of
// the experiment file that the controller, the plant or the emulator uses is translated here,
// once: `rig run --in-process` (in_process_config), `rig control` (its node configuration starts
// from controller_config) and the bus runner's emulator file (emulator_description, from
// in_process_config's plant and grasp, written by emulator_yaml) all start from these functions,
// so the bus and the in-process run cannot read one key two ways.

#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/rig_experiment/manipulation_experiment.hpp"
#include "handrig/rig_loop/in_process.hpp"
#include "handrig/plant_sensors/ft_sensor.hpp"

#include <array>
#include <string>
#include <vector>

namespace handrig::rig_resolve {

/// The grasp controller as the experiment configures it: the optimizer, the compliance, the
/// assumed friction, the phases, the motion and its start (the object's centre, identity
/// orientation), the command mode, the grasp-loss rule, and the object's radius and mass as the
/// controller models them. What depends on how it meets the hand is set for each: in process by
/// in_process_config (the plant's geometry, fingertip, gravity, cycle and tactile scale), on the
/// bus by bus_hand::controller_config_on_bus (the bus's tactile scale and the SYNC period).
grasp_controller::GraspControllerConfig controller_config(const rig_experiment::ManipulationExperiment& experiment);

/// The experiment's contacts (u_o, v_o) [rad], each given to the finger whose base is nearest in
/// longitude (rig_loop::nearest_finger_grasp), in the fingers' order.
std::array<manipulation::Vec2, hand_description::kFingers> initial_contacts_rad(const rig_experiment::ManipulationExperiment& experiment,
                                                             const hand_description::HandGeometry& geometry);

/// The scale of the tactile codes the bus carries (docs/protocol.md: 8-bit taxel codes of
/// canopen::kTactilePressureKpaPerCount): the in-process plant produces exactly these codes and
/// the controller reads them at this scale. On the bus the same constant of drivers/canopen is
/// used by the layers that speak CAN and may not link rig/: the controller node
/// (controllers/bus_hand: controller_config_on_bus sets pascal_per_count) and the emulator's
/// tactile binding (plant_models/emulator encodes the plant's pressure in bus counts).
struct TactileScale {
  int bits{0};                  ///< code width (bus_tactile_scale(): 8)
  double pascal_per_count{0.0};  ///< [Pa] a count
  [[nodiscard]] double full_scale_pressure_pa() const noexcept {
    return pascal_per_count * static_cast<double>((1U << static_cast<unsigned>(bits)) - 1U);
  }
};
TactileScale bus_tactile_scale() noexcept;

/// The in-process run's configuration: the plant (object, friction, SYNC period, the bus's
/// tactile codes), the controller (controller_config, with its model of the hand and the object
/// set from the plant's: geometry, fingertip radius, gravity, cycle, tactile scale), the initial
/// grasp and the run's limits.
rig_loop::InProcessConfig in_process_config(const rig_experiment::ManipulationExperiment& experiment);

/// One fault the emulator injects (an entry of rig emulate's faults.schedule, docs/emulator.md).
struct EmulatorFault {
  std::string device{};     ///< "ft0", "joint1", "tactile2"
  std::string kind{};       ///< "silent" or "drop"
  double start_s{0.0};      ///< [s]
  double fraction{0.0};     ///< drop: the probability a frame is lost
  double duration_s{0.0};   ///< drop: how long [s]; 0 = to the end (the key is then left out)
  std::size_t experiment_fault{0};  ///< the experiment's faults[] entry it comes from
};

/// `rig emulate`'s configuration as the experiment resolves it: the plant and grasp of
/// in_process_config (so the emulator runs the plant the in-process run steps), the bus, and the
/// experiment's faults as emulator faults (ft_lost: silent on ft<f>; frame_loss: drop on the
/// finger's three devices).
struct EmulatorDescription {
  std::string source{};  ///< the experiment file, for the emitted file's comment
  bool lockstep{true};
  double sync_period_s{0.001};
  std::string bus_layout{"one_bus"};
  std::vector<std::string> interfaces{};
  double object_radius_m{0.0};
  double object_mass_kg{0.0};
  kinematics::Vec3 object_position_m{kinematics::Vec3::Zero()};  ///< W [m]
  double squeeze_depth_m{0.0};
  /// Each finger's contact site on the object: the one (u_o, v_o) -> site conversion,
  /// hand_description::object_chart_site, of in_process_config's grasp.
  std::array<hand_description::ContactSite, hand_description::kFingers> sites{};
  double friction_coefficient{0.5};
  double torsion_friction_m{0.0};  ///< the skin's spinning friction [m] (plant.mu_torsion_m)
  /// The F/T sensors' noise, bias and seed (experiment plant.ft), as the in-process plant has them.
  plant_sensors::FtSensorConfig ft{};
  /// The tactile arrays' scan period in SYNCs: the one the controller's proxies expect.
  int tactile_period_cycles{10};
  std::vector<EmulatorFault> faults{};
};

EmulatorDescription emulator_description(const rig_experiment::ManipulationExperiment& experiment,
                                         const std::vector<std::string>& interfaces, bool lockstep);

/// The description as rig emulate's YAML file (the keys of rig/emulate/examples/hand.yaml).
std::string emulator_yaml(const EmulatorDescription& description);

}  // namespace handrig::rig_resolve
