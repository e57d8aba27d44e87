#pragma once
// A `kind: manipulation` experiment file (docs/experiments.md) as typed settings with defaults,
// read in this one place: `rig run` (in process and the bus runner, which derives the emulator's
// configuration from it) and `rig control` (the controller node's configuration) both start
// from ManipulationExperiment.
//
// Errors are thrown at set-up as rig_support::ConfigError (a std::invalid_argument), naming the file,
// the key and its line:
//   rig run: lift.yaml: controller.phases.hold_s (line 31): must be >= 0
// Unknown keys are errors, except the top-level section `emulator` (reserved).

#include "handrig/rig_support/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <optional>
#include <string>
#include <vector>

namespace handrig::rig_experiment {

/// The longest run an experiment may plan [s], from run.max_duration_s or the phases: a day of
/// simulated time (8.64e7 cycles at 1 kHz). Longer is refused at set-up, before a run directory
/// exists, instead of failing to size the run's buffers.
inline constexpr double kMaxRunDurationS{86400.0};

/// The heartbeat producer time of the hand's devices [s] (docs/protocol.md: every 100 ms; the
/// emulator's and the codecs' canopen::kHeartbeatPeriod, which this layer, knowing no CAN, does
/// not include): controller.heartbeat_timeout_s must exceed it.
inline constexpr double kDeviceHeartbeatPeriodS{0.1};

/// A fault the experiment injects at a simulated time.
struct ScheduledFault {
  /// `ft_lost`: the finger's F/T sensor stops answering (on the bus: the emulator's `silent`
  /// fault on ft<finger>, so its heartbeat stops and the controller reports it lost; in process:
  /// its readings stop and its devices are reported lost, the heartbeat consumer's verdict).
  /// `frame_loss`: each frame of the finger's three devices is lost with probability `fraction`
  /// (the emulator's `drop` fault; that finger's bus in bus_per_finger); the bus only.
  std::string type{"ft_lost"};
  std::size_t finger{0};  ///< 0-based, in the hand description's order
  double at_s{0.0};       ///< controller time [s]
  double fraction{0.0};   ///< frame_loss: probability that a frame is lost, (0, 1]
  double duration_s{0.0}; ///< frame_loss: how long [s]; 0 = to the end of the run
};

struct ManipulationExperiment {
  std::string name{};
  std::string description{};
  std::string source{};  ///< the file it was read from
  /// The `--set KEY=VALUE` applied to the file before it was read (rig_experiment::apply_overrides),
  /// in order: config.yaml lists them.
  std::vector<std::string> overrides{};

  // plant: the emulated object and contact (the truth the controller does not know).
  double object_radius_m{0.122};  ///< R [m] (paper's experiments: 122 mm)
  double object_mass_kg{0.6};     ///< [kg] (paper: 600 g)
  double plant_mu{0.5};           ///< Coulomb friction of the fingertip skin on the object
  /// The skin's torsional friction [m]: the moment about the normal a contact holds per newton of
  /// normal force (contact_world::ContactSurfaceParams::torsion_friction_m). 0: none, point contacts.
  double plant_mu_torsion_m{0.0};
  /// plant.ft: the fingertip F/T sensors' error (plant_sensors::FtSensorConfig), the same for the
  /// three; finger i's noise is seeded with seed + i. Defaults are the sensor model's.
  struct FtError {
    double force_noise_n{0.02};          ///< white noise per force channel, standard deviation [N]
    double torque_noise_n_m{0.0005};     ///< per torque channel [N m]
    std::array<double, 3> force_bias_n{0.0, 0.0, 0.0};     ///< added to every reading, sensor frame [N]
    std::array<double, 3> torque_bias_n_m{0.0, 0.0, 0.0};  ///< [N m]
    std::uint64_t seed{1};
  } plant_ft{};

  // grasp: where the fingers start.
  std::array<double, 3> object_center_m{0.0, 0.0, 0.40};  ///< object centre in W [m]
  /// (u_o, v_o) [deg] per contact, in any order: each goes to the finger nearest in longitude.
  std::array<std::array<double, 2>, 3> contacts_deg{{{0.0, 151.8}, {0.0, -94.5}, {0.0, 34.5}}};
  double squeeze_depth_m{0.5e-3};  ///< fingertips start this far inside the sphere [m]

  // controller
  std::string algorithm{"newton-recursive"};  ///< the optimizer in the loop (gfo names)
  std::string representation{"hhm"};
  double compliance_m_per_n_s{0.001};  ///< C_i = c [I_3x3 0]^T [m/(N s)] (paper: 0.001)
  double controller_mu{0.5};           ///< the mu the optimizer assumes
  /// The contact model the optimizer and the law use: `pcwf` (point contact with friction, the
  /// paper's experiments) or `soft` (soft finger: a moment about the normal too, bounded by
  /// controller_mu_torsion_m times the normal force).
  std::string contact_model{"pcwf"};
  double controller_mu_torsion_m{0.0};  ///< soft only: the mu_t the optimizer assumes [m]
  /// The object's mass the controller assumes [kg] (its weight in the wrench to resist); nullopt
  /// in the file: the plant's (plant.object.mass_kg), a controller that knows the object.
  std::optional<double> controller_object_mass_kg{};
  double bring_up_timeout_s{5.0};
  double grasp_settle_s{0.5};
  double motion_duration_s{10.0};
  double hold_s{0.5};
  double release_s{0.5};
  std::array<double, 6> twist{0, 0, 1, 0, 0, 0};  ///< unit spatial twist of the motion, in W
  double amount{0.100};                           ///< along it [m] (or [rad])
  bool regrasp{false};  ///< roll the contacts to three symmetric points of u_o = 0 during the motion
  double control_period_s{0.001};
  /// What the joint controllers are sent: `position` (CSP, the default: docs/controller.md) or
  /// `velocity` (CSV, the paper's q-dot).
  std::string command_mode{"position"};
  /// The controller's heartbeat consumer time [s]: three producer periods and a margin
  /// (bus_hand::BusHandConfig::heartbeat_timeout's default); must exceed kDeviceHeartbeatPeriodS.
  double heartbeat_timeout_s{0.35};
  /// The controller's staleness budget [cycles]: a device expected to send process data that
  /// sends none in more consecutive cycles is lost (bus_hand::BusHandConfig); 1..1000.
  int staleness_budget_cycles{20};
  // controller.grasp_lost: when a finger's measured contact counts as lost (docs/controller.md
  // "Grasp lost"; grasp_controller::GraspLossConfig, grasp_controller::SupervisorConfig::grasp_lost_after_s).
  double grasp_lost_after_s{0.02};                    ///< evidence this long in a row is a lost grasp [s]
  double grasp_lost_min_normal_force_share{0.25};     ///< force evidence: F/T normal below this share of the desired
  double grasp_lost_min_checked_normal_force_n{0.5};  ///< ... where the desired normal force is at least this [N]
  int tactile_period_cycles{10};     ///< SYNCs between tactile scans (5..1000)

  // bus (the bus runner and --virtual-bus; the in-process run has no bus)
  /// one_bus | bus_per_finger (the default: one bus carries a finger's 1 kHz traffic at about
  /// half load, all three fingers' do not fit on one; docs/protocol.md "Bus load").
  std::string bus_layout{"bus_per_finger"};
  std::vector<std::string> bus_interfaces{}; ///< named interfaces (empty: the runner provides a bus)
  /// The in-process bus's wire (`rig run --virtual-bus`): frames take their bits' time at these
  /// rates. nullopt (`bus.wire: none`): frames take no time. A SocketCAN interface has its own
  /// bit rate (ip link); the bus runner says so in the summary.
  struct BusWire {
    double nominal_bit_per_s{1'000'000.0};
    double data_bit_per_s{5'000'000.0};
  };
  std::optional<BusWire> bus_wire{BusWire{}};

  // run
  double max_duration_s{0.0};  ///< 0 in the file: every phase's length (bring-up timeout included) + 1 s
  double run_on_after_fault_s{1.0};
  /// run.record: `full` (signals.csv and plant.csv, every cycle) or `summary` (summary.json and
  /// events.jsonl only: a campaign's thousand runs need not keep 43 MB of tables each). In one
  /// process and lockstep only: the real-time and bus runs measure the truth from the tables.
  bool record_tables{true};
  std::vector<ScheduledFault> faults{};
};

/// Reads a `kind: manipulation` document (`root`, from `file`). Throws rig_support::ConfigError.
ManipulationExperiment parse_manipulation(const YAML::Node& root, const std::string& file);

/// The resolved configuration (every default filled in) as YAML, for the run's config.yaml;
/// `mode` says how it ran ("in-process", "bus").
std::string resolved_yaml(const ManipulationExperiment& experiment, const std::string& mode);

}  // namespace handrig::rig_experiment
