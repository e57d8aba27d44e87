#pragma once
// Serial chains in product-of-exponentials form:
//   g_st(q) = exp(xi_1^ q_1) ... exp(xi_N^ q_N) g_st(0),
// with the unit joint twists xi_i and the home configuration g_st(0) expressed in the chain's base
// frame S. The spatial Jacobian J_s maps q_dot to the spatial velocity of the tool frame T
// (V_st^s, in S), the body Jacobian J_b to its body velocity (V_st^b, in T); J_s = Ad_g J_b.
// Joint torques from a wrench on the tool: tau = J_s^T F^s = J_b^T F^b (F^s about S's origin, in S
// coordinates; F^b about T's origin, in T coordinates).
// Header-only templates on the joint count; nothing allocates.

#include "handrig/kinematics/se3.hpp"

#include <array>
#include <cstddef>
#include <cmath>
#include <numbers>

namespace handrig::kinematics {

template <int N>
using JointVector = Eigen::Matrix<double, N, 1>;
template <int N>
using Jacobian = Eigen::Matrix<double, 6, N>;

template <int N>
struct PoeChain {
  static constexpr int kJoints{N};
  /// Unit joint twists xi_i = (v_i, w_i) in the base frame S at q = 0 (v [m], w dimensionless).
  std::array<Vec6, static_cast<std::size_t>(N)> twists{};
  /// g_st(0): the tool frame's pose in S at q = 0.
  Se3 home{};
  /// Joint limits [rad] (or [m] for prismatic joints).
  JointVector<N> lower_limits{JointVector<N>::Constant(-std::numbers::pi)};
  JointVector<N> upper_limits{JointVector<N>::Constant(std::numbers::pi)};
};

/// g_st(q): the tool frame's pose in the base frame for joint positions q [rad].
template <int N>
Se3 forward_kinematics(const PoeChain<N>& chain, const JointVector<N>& q) {
  Se3 g{};
  for (int i{0}; i < N; ++i) {
    g = g * exp_se3(chain.twists[static_cast<std::size_t>(i)] * q(i));
  }
  return g * chain.home;
}

/// J_s(q): column i is Ad_(exp(xi_1 q_1) ... exp(xi_(i-1) q_(i-1))) xi_i; in S.
template <int N>
Jacobian<N> spatial_jacobian(const PoeChain<N>& chain, const JointVector<N>& q) {
  Jacobian<N> j;
  Se3 g{};
  for (int i{0}; i < N; ++i) {
    const Vec6& xi{chain.twists[static_cast<std::size_t>(i)]};
    j.col(i) = adjoint(g) * xi;
    g = g * exp_se3(xi * q(i));
  }
  return j;
}

/// g_st(q) and J_s(q) together.
template <int N>
struct PoseAndJacobian {
  Se3 pose{};                                   ///< g_st(q), in S
  Jacobian<N> spatial_jacobian{Jacobian<N>::Zero()};  ///< J_s(q), in S
};

/// forward_kinematics and spatial_jacobian in one pass: both are products of the same joint
/// exponentials, taken here once instead of twice (the exponentials are most of the cost). The
/// products are formed in the same order as in those two functions, so the results are the same
/// bits as theirs.
template <int N>
PoseAndJacobian<N> pose_and_spatial_jacobian(const PoeChain<N>& chain, const JointVector<N>& q) {
  PoseAndJacobian<N> out;
  Se3 g{};
  for (int i{0}; i < N; ++i) {
    const Vec6& xi{chain.twists[static_cast<std::size_t>(i)]};
    out.spatial_jacobian.col(i) = adjoint(g) * xi;
    g = g * exp_se3(xi * q(i));
  }
  out.pose = g * chain.home;
  return out;
}

/// J_b = Ad_(g_st)^-1 J_s from a pose and spatial Jacobian already computed; in the tool frame T.
template <int N>
Jacobian<N> body_jacobian(const PoseAndJacobian<N>& k) {
  return adjoint_inverse(k.pose) * k.spatial_jacobian;
}

/// J_b(q) = Ad_(g_st(q))^-1 J_s(q); in the tool frame T.
template <int N>
Jacobian<N> body_jacobian(const PoeChain<N>& chain, const JointVector<N>& q) {
  return body_jacobian(pose_and_spatial_jacobian(chain, q));
}

struct IkOptions {
  int max_iterations{100};
  /// Stop when the tool's pose error (body exponential coordinates) is below these.
  double position_tolerance_m{1e-9};
  double orientation_tolerance_rad{1e-9};
  /// Levenberg-Marquardt damping [m^2 or rad^2]: keeps steps bounded near singularities.
  double damping{1e-6};
  /// The largest joint change per iteration [rad], so that Newton stays in one IK branch.
  double max_step_rad{0.2};
};

struct IkResult {
  bool converged{false};
  int iterations{0};
  double position_error_m{0.0};
  double orientation_error_rad{0.0};
};

/// Damped Newton on the body pose error log(g_st(q)^-1 g_target): finds q with
/// g_st(q) = target_pose (in S) starting from `q` (in/out, [rad]), clamped to the joint limits.
/// Intended for set-up (placing fingers), not for a real-time loop.
template <int N>
IkResult inverse_kinematics(const PoeChain<N>& chain, const Se3& target_pose, JointVector<N>& q,
                            const IkOptions& options = {}) {
  IkResult result{};
  for (int it{0}; it < options.max_iterations; ++it) {
    const Se3 g{forward_kinematics(chain, q)};
    const Vec6 error_body{log_se3(g.inverse() * target_pose)};
    result.iterations = it;
    result.position_error_m = (target_pose.translation - g.translation).norm();
    result.orientation_error_rad = error_body.tail<3>().norm();
    if (result.position_error_m < options.position_tolerance_m &&
        result.orientation_error_rad < options.orientation_tolerance_rad) {
      result.converged = true;
      return result;
    }
    const Jacobian<N> jb{body_jacobian(chain, q)};
    const Eigen::Matrix<double, 6, 6> jjt{jb * jb.transpose() +
                                          options.damping * Eigen::Matrix<double, 6, 6>::Identity()};
    JointVector<N> dq{jb.transpose() * jjt.ldlt().solve(error_body)};
    const double largest{dq.cwiseAbs().maxCoeff()};
    if (largest > options.max_step_rad) dq *= options.max_step_rad / largest;
    q = (q + dq).cwiseMax(chain.lower_limits).cwiseMin(chain.upper_limits);
  }
  result.iterations = options.max_iterations;
  return result;
}

}  // namespace handrig::kinematics
