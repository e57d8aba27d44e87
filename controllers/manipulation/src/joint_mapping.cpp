#include "handrig/manipulation/joint_mapping.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace handrig::manipulation {

void validate(const JointMappingConfig& config) {
  if (!(config.cycle_s > 0.0)) throw std::invalid_argument{"JointMappingConfig: cycle_s must be > 0"};
  if (!(config.velocity_limit_rad_s.minCoeff() > 0.0))
    throw std::invalid_argument{"JointMappingConfig: velocity_limit_rad_s must be > 0 for every joint"};
  if (!(config.limit_margin_rad >= 0.0)) throw std::invalid_argument{"JointMappingConfig: limit_margin_rad must be >= 0"};
  if (!(config.singular_value_threshold >= 0.0))
    throw std::invalid_argument{"JointMappingConfig: singular_value_threshold must be >= 0"};
  if (!(config.max_damping >= 0.0)) throw std::invalid_argument{"JointMappingConfig: max_damping must be >= 0"};
}

JointCommand map_fingertip_twist(const hand_description::FingerChain& chain, const FingerJoints& q_measured,
                                 const FingerJoints& q_setpoint, const Vec6& twist_t, CommandMode mode,
                                 const JointMappingConfig& config) noexcept {
  return map_fingertip_twist(chain, kinematics::body_jacobian(chain, q_measured), q_measured, q_setpoint, twist_t, mode,
                             config);
}

JointCommand map_fingertip_twist(const hand_description::FingerChain& chain, const kinematics::Jacobian<6>& jb,
                                 const FingerJoints& q_measured, const FingerJoints& q_setpoint, const Vec6& twist_t,
                                 CommandMode mode, const JointMappingConfig& config) noexcept {
  JointCommand out{};
  const Mat6 jjt{jb * jb.transpose()};
  double lambda2{0.0};
  // Only sigma_min below the threshold damps. Where it is well above (the usual case), a Cholesky
  // factorization of J J^T - (1 + m) t^2 I settles that at a small part of the symmetric
  // eigensolver's cost (which was most of this function's): it succeeds only if
  // lambda_min(J J^T) > (1 + m) t^2 less rounding of order 1e-15 |J J^T|, far inside the margin
  // m t^2 (4e-6 at t = 0.02), where the eigensolver's value, as accurate, gives no damping
  // either. Anything nearer the threshold takes the eigensolver, so the command is the same.
  constexpr double kMargin{0.01};
  const double t2{config.singular_value_threshold * config.singular_value_threshold};
  if (t2 > 0.0 && Eigen::LLT<Mat6>{jjt - (1.0 + kMargin) * t2 * Mat6::Identity()}.info() == Eigen::Success) {
    out.min_singular_value = config.singular_value_threshold * std::sqrt(1.0 + 0.5 * kMargin);  // a lower bound
  } else {
    const Eigen::SelfAdjointEigenSolver<Mat6> eig{jjt, Eigen::EigenvaluesOnly};
    out.min_singular_value = std::sqrt(std::max(eig.eigenvalues()(0), 0.0));
    if (out.min_singular_value < config.singular_value_threshold) {
      const double ratio{out.min_singular_value / config.singular_value_threshold};
      lambda2 = config.max_damping * config.max_damping * (1.0 - ratio * ratio);
    }
  }
  out.damping = std::sqrt(lambda2);
  const Mat6 damped{jjt + lambda2 * Mat6::Identity()};
  FingerJoints qd{jb.transpose() * damped.ldlt().solve(twist_t)};
  // Velocity limits: scale the vector.
  double scale{1.0};
  for (int j{0}; j < 6; ++j) {
    const double limit{config.velocity_limit_rad_s(j)};
    if (std::abs(qd(j)) > limit) {
      ++out.velocity_clamps;
      scale = std::min(scale, limit / std::abs(qd(j)));
    }
  }
  qd *= scale;
  // Joint limits on the next set-point.
  const double dt{config.cycle_s};
  const FingerJoints& base{mode == CommandMode::position ? q_setpoint : q_measured};
  for (int j{0}; j < 6; ++j) {
    const double lo{chain.lower_limits(j) + config.limit_margin_rad};
    const double hi{chain.upper_limits(j) - config.limit_margin_rad};
    const double next{base(j) + qd(j) * dt};
    const double clamped{std::clamp(next, lo, hi)};
    if (clamped != next) {
      ++out.position_clamps;
      // Never drive further out; towards the range at most at the velocity limit.
      qd(j) = std::clamp((clamped - base(j)) / dt, -config.velocity_limit_rad_s(j), config.velocity_limit_rad_s(j));
    }
  }
  out.velocity_rad_s = qd;
  out.position_rad = base + qd * dt;
  return out;
}

}  // namespace handrig::manipulation
