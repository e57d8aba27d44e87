#include "handrig/manipulation/object_estimate.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>

namespace handrig::manipulation {

ObjectTwistEstimate estimate_object_twist(const std::array<FingerMotion, hand_description::kFingers>& fingers) noexcept {
  Mat6 ata{Mat6::Zero()};
  Vec6 atb{Vec6::Zero()};
  int rows{0};
  auto add_row = [&](const Vec6& a, double b) {
    ata += a * a.transpose();
    atb += a * b;
    ++rows;
  };
  for (const FingerMotion& f : fingers) {
    if (!f.touching) continue;
    const Vec3& p{f.contact_point_w_m};
    // Velocity of the material point at p: v + w x p = v - p x w, i.e. [I, -p^] (v, w).
    const Vec3 tip_velocity{f.tip_twist_spatial_w.head<3>() + f.tip_twist_spatial_w.tail<3>().cross(p)};
    const Mat3 minus_p_hat{-kinematics::hat(p)};
    for (int r{0}; r < 3; ++r) {
      Vec6 a;
      a.head<3>() = Vec3::Unit(r);
      a.tail<3>() = minus_p_hat.row(r).transpose();
      add_row(a, tip_velocity(r));
    }
    if (f.kind == ContactKind::soft_finger) {
      Vec6 a{Vec6::Zero()};
      a.tail<3>() = f.normal_w;
      add_row(a, f.normal_w.dot(f.tip_twist_spatial_w.tail<3>()));
    }
  }
  ObjectTwistEstimate out{};
  if (rows < 6) return out;
  const Eigen::SelfAdjointEigenSolver<Mat6> eig{ata, Eigen::EigenvaluesOnly};
  const double largest{eig.eigenvalues()(5)};
  // Rank test: a direction the contacts do not see (collinear contacts) has a vanishing eigenvalue.
  if (!(largest > 0.0) || eig.eigenvalues()(0) < 1e-9 * largest) return out;
  out.twist_spatial_w = ata.ldlt().solve(atb);
  out.valid = out.twist_spatial_w.allFinite();
  // The velocity mismatch left at the contacts (rolling leaves none; sliding does).
  double sum2{0.0};
  int contacts{0};
  for (const FingerMotion& f : fingers) {
    if (!f.touching) continue;
    ++contacts;
    const Vec3& p{f.contact_point_w_m};
    const Vec3 tip_velocity{f.tip_twist_spatial_w.head<3>() + f.tip_twist_spatial_w.tail<3>().cross(p)};
    const Vec3 object_velocity{out.twist_spatial_w.head<3>() + out.twist_spatial_w.tail<3>().cross(p)};
    sum2 += (object_velocity - tip_velocity).squaredNorm();
  }
  out.residual_m_s = std::sqrt(sum2 / static_cast<double>(3 * contacts));
  return out;
}

Se3 integrate_spatial(const Se3& pose_w, const Vec6& twist_spatial_w, double dt_s) noexcept {
  return kinematics::exp_se3(twist_spatial_w * dt_s) * pose_w;
}

}  // namespace handrig::manipulation
