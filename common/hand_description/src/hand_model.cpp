#include "handrig/hand_description/hand_model.hpp"

#include <stdexcept>
#include <string>

namespace handrig::hand_description {

HandModel make_hand_model(const HandGeometry& geometry) {
  const FingerLinks& l{geometry.links};
  if (!(l.shoulder_height_m > 0.0) || !(l.upper_arm_m > 0.0) || !(l.forearm_m > 0.0) ||
      !(l.wrist_to_tip_m > 0.0) || !(l.sensor_to_tip_m >= 0.0) || !(geometry.base_radius_m > 0.0))
    throw std::invalid_argument{"HandGeometry: lengths must be > 0"};
  const double h{l.shoulder_height_m};
  const double a{l.upper_arm_m};
  const double b{l.forearm_m};
  const kinematics::Vec3 wrist{b, 0.0, h + a};
  FingerChain chain{};
  chain.twists = {kinematics::revolute_twist(kinematics::Vec3::UnitZ(), kinematics::Vec3::Zero()),
                  kinematics::revolute_twist(kinematics::Vec3::UnitY(), kinematics::Vec3{0.0, 0.0, h}),
                  kinematics::revolute_twist(kinematics::Vec3::UnitY(), kinematics::Vec3{0.0, 0.0, h + a}),
                  kinematics::revolute_twist(kinematics::Vec3::UnitX(), wrist),
                  kinematics::revolute_twist(kinematics::Vec3::UnitY(), wrist),
                  kinematics::revolute_twist(kinematics::Vec3::UnitX(), wrist)};
  // Columns: x_T = -z_B, y_T = y_B, z_T = x_B.
  chain.home.rotation << 0.0, 0.0, 1.0,  //
      0.0, 1.0, 0.0,                     //
      -1.0, 0.0, 0.0;
  chain.home.translation = kinematics::Vec3{b + l.wrist_to_tip_m, 0.0, h + a};
  chain.lower_limits = geometry.lower_limits_rad;
  chain.upper_limits = geometry.upper_limits_rad;

  HandModel hand{};
  for (std::size_t i{0}; i < kFingers; ++i) {
    const double phi{geometry.base_angles_rad[i]};
    FingerModel& f{hand[i]};
    f.chain = chain;
    f.base_pose_w.rotation = kinematics::exp_so3(kinematics::Vec3{0.0, 0.0, phi + M_PI});
    f.base_pose_w.translation = geometry.base_radius_m * kinematics::Vec3{std::cos(phi), std::sin(phi), 0.0};
    f.tip_to_sensor.translation = kinematics::Vec3{0.0, 0.0, -l.sensor_to_tip_m};
  }
  return hand;
}

kinematics::Se3 fingertip_pose_w(const FingerModel& finger, const FingerJoints& q) {
  return fingertip_pose_w(finger, kinematics::forward_kinematics(finger.chain, q));
}

kinematics::Se3 fingertip_pose_w(const FingerModel& finger, const kinematics::Se3& chain_pose) {
  return finger.base_pose_w * chain_pose;
}

ContactSite object_chart_site(double u_o_rad, double v_o_rad) noexcept {
  return ContactSite{.longitude_rad = v_o_rad, .latitude_rad = -u_o_rad};
}

kinematics::Vec3 outward_normal(const ContactSite& site) noexcept {
  const double cu{std::cos(site.latitude_rad)};
  return kinematics::Vec3{cu * std::cos(site.longitude_rad), cu * std::sin(site.longitude_rad), std::sin(site.latitude_rad)};
}

kinematics::Se3 fingertip_pose_for_contact(const kinematics::Vec3& object_center_w_m, double object_radius_m,
                                    double fingertip_radius_m, const ContactSite& site, double depth_m) {
  const kinematics::Vec3 n{outward_normal(site)};
  const kinematics::Vec3 z_t{-n};
  kinematics::Vec3 x_t{-kinematics::Vec3::UnitZ() + z_t.z() * z_t};  // -z_W minus its part along z_T
  if (x_t.norm() < 1e-9) x_t = kinematics::Vec3::UnitX();       // contact at a pole: any x will do
  x_t.normalize();
  kinematics::Se3 pose{};
  pose.rotation.col(0) = x_t;
  pose.rotation.col(1) = z_t.cross(x_t);
  pose.rotation.col(2) = z_t;
  pose.translation = object_center_w_m + (object_radius_m + fingertip_radius_m - depth_m) * n;
  return pose;
}

std::array<FingerJoints, kFingers> solve_grasp(const HandModel& hand, const kinematics::Vec3& object_center_w_m,
                                               double object_radius_m, double fingertip_radius_m,
                                               const std::array<ContactSite, kFingers>& sites,
                                               double depth_m) {
  std::array<FingerJoints, kFingers> q{};
  for (std::size_t i{0}; i < kFingers; ++i) {
    const kinematics::Se3 target_w{fingertip_pose_for_contact(object_center_w_m, object_radius_m,
                                                       fingertip_radius_m, sites[i], depth_m)};
    const kinematics::Se3 target_b{hand[i].base_pose_w.inverse() * target_w};
    // Start from a bent elbow rather than the stretched home pose, which is a wrist singularity.
    q[i] = (FingerJoints{} << 0.0, 0.2, -0.2, 0.0, 0.1, 0.0).finished();
    const kinematics::IkResult r{kinematics::inverse_kinematics(hand[i].chain, target_b, q[i])};
    if (!r.converged)
      throw std::runtime_error{"solve_grasp: finger " + std::to_string(i) + " cannot reach its site (error " +
                               std::to_string(r.position_error_m) + " m)"};
  }
  return q;
}

}  // namespace handrig::hand_description
