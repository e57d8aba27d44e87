#include "handrig/hand_plant/hand_plant.hpp"

#include <stdexcept>

namespace handrig::hand_plant {

namespace {
constexpr std::size_t kJoints{kFingers * kFingerJoints};
}

HandCommand hold(const std::array<FingerJoints, kFingers>& q) {
  HandCommand c{};
  for (std::size_t i{0}; i < kFingers; ++i)
    for (int j{0}; j < kFingerJoints; ++j)
      c.fingers[i].joints[static_cast<std::size_t>(j)] = JointCommand{JointCommandMode::position, q[i](j), 0.0};
  return c;
}

struct HandPlant::Impl {
  HandPlantConfig config{};
  HandModel model{};
  ContactWorld world;
  JointServoBank servos;
  std::vector<FtSensor> ft;  // one per finger
  TactileArray tactile;
  HandState state{};
  std::array<JointCommand, kJoints> commands{};
  std::array<double, kJoints> loads{};
  /// J_s(q) of each finger at state's joint positions, kept from read_joints for the next step's
  /// contact torques (the same q, so the same matrix: computing it once saves 6 exponentials).
  std::array<kinematics::Jacobian<kFingerJoints>, kFingers> spatial_jacobians{};

  static ContactWorldConfig world_config(const HandPlantConfig& c) {
    ContactWorldConfig w{c.world};
    w.fingertip_count = kFingers;
    return w;
  }
  static std::vector<JointServoParams> servo_params(const HandPlantConfig& c) {
    std::vector<JointServoParams> p;
    for (std::size_t i{0}; i < kFingers; ++i) {
      for (int j{0}; j < kFingerJoints; ++j) {
        JointServoParams s{c.servo[static_cast<std::size_t>(j)]};
        s.lower_limit_rad = c.geometry.lower_limits_rad(j);
        s.upper_limit_rad = c.geometry.upper_limits_rad(j);
        p.push_back(s);
      }
    }
    return p;
  }
  static TactileConfig tactile_config(const HandPlantConfig& c) {
    TactileConfig t{c.tactile};
    t.fingertip_radius_m = c.world.fingertip_radius_m;
    t.object_radius_m = c.world.object_radius_m;
    return t;
  }

  explicit Impl(const HandPlantConfig& c)
      : config{c},
        model{make_hand_model(c.geometry)},
        world{world_config(c)},
        servos{servo_params(c), c.integrator},
        tactile{tactile_config(c)} {
    ft.reserve(kFingers);
    for (std::size_t i{0}; i < kFingers; ++i) {
      FtSensorConfig f{c.ft};
      f.seed = c.ft.seed + i;
      ft.emplace_back(f);
    }
  }

  // Joint torques of the contact wrench on fingertip i: tau = J_s(q)^T F, with F the wrench
  // about the base origin in base coordinates.
  FingerJoints contact_torques(std::size_t i) const {
    const FingerState& f{state.fingers[i]};
    if (!f.contact.active) return FingerJoints::Zero();
    const kinematics::Se3 w_to_b{model[i].base_pose_w.inverse()};
    const kinematics::Vec3 force_b{w_to_b.rotation * (-f.contact.force_on_object_w_n)};
    const kinematics::Vec3 point_b{w_to_b.apply(f.contact.point_w_m)};
    kinematics::Vec6 wrench;
    wrench.head<3>() = force_b;
    wrench.tail<3>() = point_b.cross(force_b);
    return spatial_jacobians[i].transpose() * wrench;
  }

  void read_joints() {
    const auto q{servos.positions_rad()};
    const auto qd{servos.velocities_rad_per_s()};
    const auto tau{servos.motor_torques_n_m()};
    for (std::size_t i{0}; i < kFingers; ++i) {
      FingerState& f{state.fingers[i]};
      for (int j{0}; j < kFingerJoints; ++j) {
        const std::size_t k{i * kFingerJoints + static_cast<std::size_t>(j)};
        f.position_rad(j) = q[k];
        f.velocity_rad_per_s(j) = qd[k];
        f.motor_torque_n_m(j) = tau[k];
      }
      // The pose and the Jacobian from one pass over the chain's exponentials.
      const kinematics::PoseAndJacobian<kFingerJoints> k{kinematics::pose_and_spatial_jacobian(model[i].chain, f.position_rad)};
      spatial_jacobians[i] = k.spatial_jacobian;
      f.fingertip_pose_w = fingertip_pose_w(model[i], k.pose);
      f.sensor_pose_w = f.fingertip_pose_w * model[i].tip_to_sensor;
      // The spatial Jacobian gives the twist in the finger's base frame B; Ad_(g_WB) moves it to W.
      f.fingertip_twist_w = kinematics::adjoint(model[i].base_pose_w) * (k.spatial_jacobian * f.velocity_rad_per_s);
    }
  }

  void sample_sensors(TactileScan scan) {
    state.object = world.object_state();
    for (std::size_t i{0}; i < kFingers; ++i) {
      FingerState& f{state.fingers[i]};
      f.contact = world.contact(i);
      f.slip_speed_m_per_s = f.contact.active ? contact_slip_speed_m_per_s(state.object, f.fingertip_twist_w,
                                                                             f.contact.point_w_m, f.contact.normal_w)
                                              : 0.0;
      if (f.contact.active) {
        f.true_wrench_sensor = plant_sensors::point_force_wrench_in_sensor_frame(
            f.sensor_pose_w, f.contact.point_w_m, -f.contact.force_on_object_w_n);
      } else {
        f.true_wrench_sensor.setZero();
      }
      f.ft = ft[i].sample(f.true_wrench_sensor);
      if (config.sample_tactile && scan == TactileScan::sample) {
        const double normal_force{f.contact.active ? f.contact.force_on_object_w_n.dot(f.contact.normal_w) : 0.0};
        tactile.sample(f.fingertip_pose_w.inverse().apply(f.contact.point_w_m), normal_force, f.tactile);
      }
    }
  }
};

double contact_slip_speed_m_per_s(const RigidBodyState& object, const kinematics::Vec6& fingertip_twist_w,
                                  const kinematics::Vec3& point_w, const kinematics::Vec3& normal_w) noexcept {
  const kinematics::Vec3 object_point_v{object.linear_velocity_m_per_s +
                                 object.angular_velocity_rad_per_s.cross(point_w - object.position_m)};
  const kinematics::Vec3 tip_point_v{fingertip_twist_w.head<3>() + fingertip_twist_w.tail<3>().cross(point_w)};
  const kinematics::Vec3 relative{object_point_v - tip_point_v};
  return (relative - relative.dot(normal_w) * normal_w).norm();
}

HandPlant::HandPlant(const HandPlantConfig& config) : impl_{std::make_unique<Impl>(config)} {
  if (!(config.sync_period_s > 0.0)) throw std::invalid_argument{"HandPlantConfig: sync_period_s must be > 0"};
  std::array<FingerJoints, kFingers> zero{};
  for (FingerJoints& q : zero) q.setZero();
  reset(RigidBodyState{}, zero);
}
HandPlant::~HandPlant() = default;
HandPlant::HandPlant(HandPlant&&) noexcept = default;
HandPlant& HandPlant::operator=(HandPlant&&) noexcept = default;

const HandPlantConfig& HandPlant::config() const noexcept { return impl_->config; }
const HandModel& HandPlant::model() const noexcept { return impl_->model; }

void HandPlant::reset(const RigidBodyState& object, const std::array<FingerJoints, kFingers>& joints) {
  Impl& m{*impl_};
  std::array<double, kJoints> q{};
  const std::array<double, kJoints> qd{};
  for (std::size_t i{0}; i < kFingers; ++i)
    for (int j{0}; j < kFingerJoints; ++j) q[i * kFingerJoints + static_cast<std::size_t>(j)] = joints[i](j);
  m.servos.reset(q, qd);
  for (std::size_t i{0}; i < kFingers; ++i) m.ft[i].reseed(m.config.ft.seed + i);
  m.state = HandState{};
  m.read_joints();
  m.world.set_object_state(object);
  for (std::size_t i{0}; i < kFingers; ++i) m.world.set_fingertip_pose(i, m.state.fingers[i].fingertip_pose_w);
  m.sample_sensors(TactileScan::sample);
}

void HandPlant::set_finger_in_contact_simulation(std::size_t finger, bool enabled) {
  impl_->world.set_fingertip_enabled(finger, enabled);
}

PlantStatus HandPlant::step(double dt_s, const HandCommand& command, TactileScan scan) noexcept {
  Impl& m{*impl_};
  if (!(dt_s > 0.0)) return PlantStatus::invalid_argument;
  for (std::size_t i{0}; i < kFingers; ++i) {
    FingerState& f{m.state.fingers[i]};
    f.contact_torque_n_m = m.config.contact_loads_joints ? m.contact_torques(i) : FingerJoints::Zero();
    for (int j{0}; j < kFingerJoints; ++j) {
      const std::size_t k{i * kFingerJoints + static_cast<std::size_t>(j)};
      m.commands[k] = command.fingers[i].joints[static_cast<std::size_t>(j)];
      m.loads[k] = f.contact_torque_n_m(j);
    }
  }
  if (m.servos.advance(dt_s, m.commands, m.loads) != joint_servo::ServoStatus::ok) return PlantStatus::servo_failed;
  m.read_joints();
  for (std::size_t i{0}; i < kFingers; ++i) m.world.set_fingertip_target(i, m.state.fingers[i].fingertip_pose_w);
  if (m.world.step(dt_s) != contact_world::StepStatus::ok) return PlantStatus::invalid_argument;
  m.sample_sensors(scan);
  m.state.time_s += dt_s;
  return PlantStatus::ok;
}

const HandState& HandPlant::state() const noexcept { return impl_->state; }

}  // namespace handrig::hand_plant
