#pragma once
// Rigid motions SE(3) and their Lie algebra, in the conventions of Murray, Li and Sastry, "A
// Mathematical Introduction to Robotic Manipulation" (the book the paper's notation follows):
//   a twist is xi = (v, w) in R^6, linear part first; a wrench is F = (f, tau), force first;
//   Ad_g = [R, p^ R; 0, R] maps body twists to spatial twists, and F_a = Ad_g^T F_b maps a wrench
//   expressed in frame b to frame a when g = g_ab.
// Everything is fixed-size Eigen: no function here allocates.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace handrig::kinematics {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// A rigid motion g_ab = (R, p): the pose of frame b relative to frame a. `rotation` maps
/// coordinates in b to coordinates in a, `translation` [m] is b's origin in a's coordinates.
struct Se3 {
  Mat3 rotation{Mat3::Identity()};
  Vec3 translation{Vec3::Zero()};

  static Se3 identity() { return {}; }
  /// g_ab * g_bc = g_ac.
  [[nodiscard]] Se3 operator*(const Se3& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
  /// A point given in b's coordinates [m], returned in a's coordinates [m].
  [[nodiscard]] Vec3 apply(const Vec3& point_b) const { return rotation * point_b + translation; }
  /// g_ab^-1 = g_ba.
  [[nodiscard]] Se3 inverse() const {
    return {rotation.transpose(), -(rotation.transpose() * translation)};
  }
  [[nodiscard]] Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m{Eigen::Matrix4d::Identity()};
    m.topLeftCorner<3, 3>() = rotation;
    m.topRightCorner<3, 1>() = translation;
    return m;
  }
};

/// w^ : the skew-symmetric matrix with hat(w) * x = w x x.
Mat3 hat(const Vec3& w);
/// Rodrigues: exp(hat(w)) for a rotation vector w = axis * angle [rad]; any norm, including 0.
Mat3 exp_so3(const Vec3& rotation_vector_rad);
/// The rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix; robust near 0 and pi.
Vec3 log_so3(const Mat3& rotation);
/// exp(xi^) for a twist-times-angle xi = (v, w) * theta (v [m], w [rad]); |w| may be anything.
Se3 exp_se3(const Vec6& twist_coordinates);
/// The exponential coordinates xi * theta of a rigid motion (inverse of exp_se3 for |w| < pi).
Vec6 log_se3(const Se3& motion);
/// The adjoint Ad_g (6x6) of g = (R, p): [R, hat(p) R; 0, R].
Mat6 adjoint(const Se3& motion);
/// The inverse adjoint Ad_g^-1 = Ad_(g^-1), computed without inverting a 6x6.
Mat6 adjoint_inverse(const Se3& motion);
/// The unit twist of a revolute joint with unit axis `axis` through the point `point_on_axis_m`,
/// both in the frame the twist is expressed in: xi = (-w x q, w).
Vec6 revolute_twist(const Vec3& axis, const Vec3& point_on_axis_m);
/// The unit twist of a prismatic joint along unit `axis`: xi = (v, 0).
Vec6 prismatic_twist(const Vec3& axis);

}  // namespace handrig::kinematics
