#pragma once
// Fingertip twist to joint commands: damped least squares through the finger's body Jacobian,
// then the velocity and joint limits. Nothing allocates.

#include "handrig/hand_description/hand_model.hpp"
#include "handrig/manipulation/contact_kinematics.hpp"

namespace handrig::manipulation {

using hand_description::FingerJoints;

/// How the joint command is sent: CiA 402 cyclic synchronous velocity (CSV) or position (CSP).
enum class CommandMode : std::uint8_t {
  velocity,  ///< send JointCommand::velocity_rad_s; limits apply to q_measured + v dt
  position,  ///< send JointCommand::position_rad, integrated from the previous set-point
};

struct JointMappingConfig {
  double cycle_s{0.001};  ///< controller period dt [s] (> 0)
  /// |q'_j| limits [rad/s] (the plant's servos saturate at 2 rad/s).
  FingerJoints velocity_limit_rad_s{FingerJoints::Constant(2.0)};
  /// Set-points stay this far [rad] inside the chain's joint limits.
  double limit_margin_rad{0.01};
  /// Damped least squares (Nakamura-Hanafusa / Maciejewski): damping lambda^2 =
  /// lambda_max^2 (1 - (sigma_min / threshold)^2) when the smallest singular value of J_b falls
  /// below `singular_value_threshold`, 0 otherwise. sigma is in mixed units ([m] and [1]).
  double singular_value_threshold{0.02};
  double max_damping{0.02};  ///< lambda_max
};

struct JointCommand {
  FingerJoints velocity_rad_s{FingerJoints::Zero()};  ///< q' command [rad/s]
  FingerJoints position_rad{FingerJoints::Zero()};    ///< q set-point [rad] (base + q' dt)
  /// sigma_min(J_b) at q where it is within 1 % of `singular_value_threshold` or below (where the
  /// damping acts); above that, a lower bound (threshold x 1.005): the mapping only proves it
  /// there (a Cholesky factorization), since no damping depends on the value.
  double min_singular_value{0.0};
  double damping{0.0};             ///< lambda used
  int velocity_clamps{0};          ///< joints whose velocity exceeded the limit (the vector was scaled)
  int position_clamps{0};          ///< joints whose set-point was held at a joint limit
};

/// Maps the desired body twist of the fingertip frame T, `twist_t` = V^b_{W,T} [m/s, rad/s] (in
/// T), to joint velocities q' = J_b^T (J_b J_b^T + lambda^2 I)^-1 V with J_b = J_b(q_measured) the
/// body Jacobian of `chain` (in T; the base B_i is fixed in W). A q' beyond its velocity limit
/// scales the whole vector down (the fingertip keeps its direction) and counts the joints that
/// exceeded; then each joint's set-point base + q' dt (base = q_measured in Velocity mode, the
/// previous set-point `q_setpoint` in Position mode) is clamped into the limits less the margin,
/// q' recomputed from it, and counted.
JointCommand map_fingertip_twist(const hand_description::FingerChain& chain, const FingerJoints& q_measured,
                                 const FingerJoints& q_setpoint, const Vec6& twist_t, CommandMode mode,
                                 const JointMappingConfig& config) noexcept;
/// The same with J_b(q_measured) already computed (kinematics::body_jacobian of the cycle's one
/// pose_and_spatial_jacobian: the controller's cycle needs the pose and J_s at q too).
JointCommand map_fingertip_twist(const hand_description::FingerChain& chain, const kinematics::Jacobian<6>& jb,
                                 const FingerJoints& q_measured, const FingerJoints& q_setpoint, const Vec6& twist_t,
                                 CommandMode mode, const JointMappingConfig& config) noexcept;

/// Throws std::invalid_argument naming the field if `config` is unusable (dt <= 0, a limit <= 0,
/// margin < 0, threshold or damping < 0).
void validate(const JointMappingConfig& config);

}  // namespace handrig::manipulation
