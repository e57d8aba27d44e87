#pragma once
// The emulated three-fingered hand holding an object: one ODE world (object + kinematic
// fingertips), one CVODE servo bank (18 joints), three F/T sensors and three tactile arrays.
//
// step(dt, command), one call per SYNC:
//   1. joints: the servo bank integrates each finger's joints over dt with the commands and, if
//      `contact_loads_joints`, the joint torques J_s(q)^T F_s of the previous step's contact
//      wrench on the fingertip (the finger feels what it pushes on; one SYNC of lag);
//   2. fingertips: forward kinematics of the new joint positions gives each fingertip's pose at
//      the end of the step; ODE moves the kinematic fingertips there with constant velocity;
//   3. contact: ODE steps the object with gravity and the contacts;
//   4. sensors: each F/T sensor reads its fingertip's contact wrench in the sensor frame; each
//      tactile array turns the contact's location and normal force into a 16x16 image (unless the
//      step is told that no scan is read after it: TactileScan::skip).
// After construction nothing here allocates.

#include "handrig/contact_world/contact_world.hpp"
#include "handrig/plant_sensors/ft_sensor.hpp"
#include "handrig/hand_description/hand_model.hpp"
#include "handrig/joint_servo/joint_servo.hpp"
#include "handrig/plant_sensors/tactile_array.hpp"

#include <array>
#include <memory>
#include <vector>

namespace handrig::hand_plant {

// The hand this plant simulates is the shared description's (common/hand_description).
using hand_description::ContactSite;
using hand_description::FingerJoints;
using hand_description::FingerModel;
using hand_description::HandGeometry;
using hand_description::HandModel;
using hand_description::kFingerJoints;
using hand_description::kFingers;
// Its parts, whose types are part of its interface (the world's bodies and contacts, the servos'
// commands, the sensors' samples and configurations).
using contact_world::ContactSample;
using contact_world::ContactWorld;
using contact_world::ContactWorldConfig;
using contact_world::RigidBodyState;
using joint_servo::InputHold;
using joint_servo::JointCommand;
using joint_servo::JointCommandMode;
using joint_servo::JointServoBank;
using joint_servo::JointServoParams;
using joint_servo::ServoIntegratorConfig;
using joint_servo::ServoMethod;
using plant_sensors::FtSample;
using plant_sensors::FtSensor;
using plant_sensors::FtSensorConfig;
using plant_sensors::TactileArray;
using plant_sensors::TactileConfig;
using plant_sensors::TactileImage;

struct HandPlantConfig {
  double sync_period_s{1e-3};  ///< the SYNC period: the step of step(command)
  HandGeometry geometry{};
  /// The object, the contact and ODE's sub-steps; `fingertip_count` is forced to 3.
  ContactWorldConfig world{};
  /// The six joints' servos of every finger; their limits are overwritten by geometry's.
  std::array<JointServoParams, kFingerJoints> servo{};
  ServoIntegratorConfig integrator{};
  /// Finger i's sensor is seeded with `ft.seed + i`.
  FtSensorConfig ft{};
  /// `fingertip_radius_m` and `object_radius_m` are taken from `world`.
  TactileConfig tactile{};
  bool contact_loads_joints{true};
  bool sample_tactile{true};  ///< false skips the 3 x 256 footprint evaluations (benchmarks)
};

struct FingerCommand {
  std::array<JointCommand, kFingerJoints> joints{};
};
struct HandCommand {
  std::array<FingerCommand, kFingers> fingers{};
};
/// Position hold of the given joint positions [rad].
HandCommand hold(const std::array<FingerJoints, kFingers>& q);

struct FingerState {
  FingerJoints position_rad{FingerJoints::Zero()};
  FingerJoints velocity_rad_per_s{FingerJoints::Zero()};
  FingerJoints motor_torque_n_m{FingerJoints::Zero()};
  FingerJoints contact_torque_n_m{FingerJoints::Zero()};  ///< J_s^T F_s applied in this step
  kinematics::Se3 fingertip_pose_w{};  ///< fingertip frame T in W
  kinematics::Se3 sensor_pose_w{};     ///< F/T sensor frame S in W
  ContactSample contact{};      ///< in W
  /// The fingertip's spatial velocity in W, (v, omega): v the velocity of the fingertip body's
  /// point at W's origin [m/s], omega its angular velocity [rad/s] (J_s q_dot, moved to W).
  kinematics::Vec6 fingertip_twist_w{kinematics::Vec6::Zero()};
  /// How fast the object's surface slides on the fingertip's at the contact: the tangential part
  /// of the object's point velocity relative to the fingertip's there [m/s]; 0 without contact.
  double slip_speed_m_per_s{0.0};
  kinematics::Vec6 true_wrench_sensor{kinematics::Vec6::Zero()};  ///< noiseless contact wrench on the fingertip, in S
  FtSample ft{};                ///< the F/T reading, in S
  TactileImage tactile{};       ///< codes, see TactileArray
};

struct HandState {
  double time_s{0.0};
  RigidBodyState object{};  ///< in W
  std::array<FingerState, kFingers> fingers{};
};

/// The slip speed at a contact point `point_w` [m] with unit normal `normal_w`: the object's
/// velocity at the point (v_o + omega_o x (p - c_o)) minus the fingertip's (v + omega x p, from
/// its spatial twist in W), less its component along the normal [m/s].
double contact_slip_speed_m_per_s(const RigidBodyState& object, const kinematics::Vec6& fingertip_twist_w,
                                  const kinematics::Vec3& point_w, const kinematics::Vec3& normal_w) noexcept;

enum class PlantStatus : std::uint8_t { ok, invalid_argument, servo_failed };

/// Whether a step computes the tactile images. A scan is read only every few SYNCs (the bus's
/// tactile period), and an image is a pure function of its step's contact (no noise, no
/// history), so skipping the steps whose images nobody reads changes none that are read; the
/// 3 x 256 footprint evaluations were most of the sensors' cost.
enum class TactileScan : std::uint8_t {
  sample,  ///< fill FingerState::tactile from this step's contact
  skip,    ///< leave FingerState::tactile as the last sampling step left it
};

class HandPlant {
 public:
  /// Throws std::invalid_argument / std::runtime_error on a bad configuration.
  explicit HandPlant(const HandPlantConfig& config);
  ~HandPlant();
  HandPlant(const HandPlant&) = delete;
  HandPlant& operator=(const HandPlant&) = delete;
  HandPlant(HandPlant&&) noexcept;
  HandPlant& operator=(HandPlant&&) noexcept;

  [[nodiscard]] const HandPlantConfig& config() const noexcept;
  [[nodiscard]] const HandModel& model() const noexcept;

  /// Puts the object at `object` and the fingers at rest at `joints` [rad], places the fingertips
  /// and samples the sensors; the time and the sensors' noise sequences restart.
  void reset(const RigidBodyState& object, const std::array<FingerJoints, kFingers>& joints);
  /// Moves a finger out of the contact simulation (its fingertip no longer collides).
  void set_finger_in_contact_simulation(std::size_t finger, bool enabled);

  /// Advances by dt_s [s] (one SYNC) under `command`; see the file comment. With
  /// TactileScan::skip the tactile images are not computed (state().fingers[i].tactile keeps the
  /// last computed one); everything else is the same.
  PlantStatus step(double dt_s, const HandCommand& command, TactileScan scan = TactileScan::sample) noexcept;
  /// One SYNC period (config().sync_period_s).
  PlantStatus step(const HandCommand& command, TactileScan scan = TactileScan::sample) noexcept {
    return step(config().sync_period_s, command, scan);
  }
  [[nodiscard]] const HandState& state() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handrig::hand_plant
