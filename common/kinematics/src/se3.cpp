#include "handrig/kinematics/se3.hpp"

#include <algorithm>
#include <cmath>

namespace handrig::kinematics {

namespace {
// Below this angle [rad] the closed forms are replaced by their Taylor series: the series'
// truncation error (~theta^4) is then far below double rounding, while the closed forms would
// divide 0 by 0.
constexpr double kSmallAngle{1e-5};
}  // namespace

Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return m;
}

Mat3 exp_so3(const Vec3& rotation_vector_rad) {
  const double theta{rotation_vector_rad.norm()};
  const Mat3 w{hat(rotation_vector_rad)};
  double a{1.0};  // sin(theta)/theta
  double b{0.5};  // (1 - cos(theta))/theta^2
  if (theta > kSmallAngle) {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / (theta * theta);
  } else {
    const double t2{theta * theta};
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
  }
  return Mat3::Identity() + a * w + b * w * w;
}

Vec3 log_so3(const Mat3& rotation) {
  const double cos_theta{std::clamp((rotation.trace() - 1.0) * 0.5, -1.0, 1.0)};
  const double theta{std::acos(cos_theta)};
  const Vec3 vee{rotation(2, 1) - rotation(1, 2), rotation(0, 2) - rotation(2, 0),
                 rotation(1, 0) - rotation(0, 1)};
  if (theta < kSmallAngle) {
    return 0.5 * (1.0 + theta * theta / 6.0) * vee;
  }
  if (theta < M_PI - 1e-3) {
    return (theta / (2.0 * std::sin(theta))) * vee;
  }
  // Near pi, sin(theta) -> 0 and the antisymmetric part loses the axis; recover it from the
  // symmetric part, R + R^T = 2 I cos + 2 (1 - cos) w w^T, taking the largest diagonal for accuracy.
  const Mat3 s{(rotation + rotation.transpose()) * 0.5 - cos_theta * Mat3::Identity()};
  Eigen::Index k{0};
  s.diagonal().maxCoeff(&k);
  Vec3 axis{s.col(k) / std::sqrt(std::max(s(k, k), 1e-300))};
  axis.normalize();
  // The sign of the axis is fixed by the (small but nonzero) antisymmetric part.
  if (axis.dot(vee) < 0.0) axis = -axis;
  return theta * axis;
}

namespace {
// The inverse of the left Jacobian V of SO(3), v = V(phi)^-1 p: used by log of SE(3) (exp_se3
// forms V itself).
Mat3 left_jacobian_inverse(const Vec3& phi) {
  const double theta{phi.norm()};
  const Mat3 w{hat(phi)};
  double d{1.0 / 12.0};  // (1 - theta sin / (2 (1 - cos))) / theta^2
  if (theta > kSmallAngle) {
    const double t2{theta * theta};
    d = (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) / t2;
  }
  return Mat3::Identity() - 0.5 * w + d * w * w;
}
}  // namespace

Se3 exp_se3(const Vec6& twist_coordinates) {
  // exp(xi^) = (exp_so3(phi), V(phi) v), V(phi) = I + (1 - cos)/theta^2 phi^ + (theta - sin)/theta^3
  // phi^^2 the left Jacobian of SO(3). The rotation's and V's coefficients share theta, hat(phi)
  // and one sincos (the chains' kinematics take 6 of these per finger per pass); each
  // coefficient and sum is formed as exp_so3 and the former separate left_jacobian formed them,
  // so the results are the same bits.
  const Vec3 v{twist_coordinates.head<3>()};
  const Vec3 phi{twist_coordinates.tail<3>()};
  const double theta{phi.norm()};
  const Mat3 w{hat(phi)};
  double a{1.0};        // sin(theta)/theta
  double b{0.5};        // (1 - cos(theta))/theta^2, the rotation's
  double jb{0.5};       // the same, V's (V keeps only the series' constant below kSmallAngle)
  double jc{1.0 / 6.0};  // (theta - sin)/theta^3
  if (theta > kSmallAngle) {
    const double sin_theta{std::sin(theta)};
    const double cos_theta{std::cos(theta)};
    const double t2{theta * theta};
    a = sin_theta / theta;
    b = (1.0 - cos_theta) / (theta * theta);
    jb = (1.0 - cos_theta) / t2;
    jc = (theta - sin_theta) / (t2 * theta);
  } else {
    const double t2{theta * theta};
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
  }
  const Mat3 rotation{Mat3::Identity() + a * w + b * w * w};
  const Mat3 jacobian{Mat3::Identity() + jb * w + jc * w * w};
  return {rotation, jacobian * v};
}

Vec6 log_se3(const Se3& motion) {
  const Vec3 phi{log_so3(motion.rotation)};
  Vec6 xi;
  xi.head<3>() = left_jacobian_inverse(phi) * motion.translation;
  xi.tail<3>() = phi;
  return xi;
}

Mat6 adjoint(const Se3& motion) {
  Mat6 ad{Mat6::Zero()};
  ad.topLeftCorner<3, 3>() = motion.rotation;
  ad.topRightCorner<3, 3>() = hat(motion.translation) * motion.rotation;
  ad.bottomRightCorner<3, 3>() = motion.rotation;
  return ad;
}

Mat6 adjoint_inverse(const Se3& motion) {
  const Mat3 rt{motion.rotation.transpose()};
  Mat6 ad{Mat6::Zero()};
  ad.topLeftCorner<3, 3>() = rt;
  ad.topRightCorner<3, 3>() = -rt * hat(motion.translation);
  ad.bottomRightCorner<3, 3>() = rt;
  return ad;
}

Vec6 revolute_twist(const Vec3& axis, const Vec3& point_on_axis_m) {
  Vec6 xi;
  xi.head<3>() = -axis.cross(point_on_axis_m);
  xi.tail<3>() = axis;
  return xi;
}

Vec6 prismatic_twist(const Vec3& axis) {
  Vec6 xi{Vec6::Zero()};
  xi.head<3>() = axis;
  return xi;
}

}  // namespace handrig::kinematics
