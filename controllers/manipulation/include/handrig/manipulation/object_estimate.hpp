#pragma once
// The object's motion from the fingers' motion (the grasp constraint under rolling), for a caller
// that wants the object's orientation from measurement rather than from its reference: each cycle
// estimate the object's twist from the fingertips' twists (J_s q' from the joints' measured
// velocities) and integrate it. A sphere's orientation cannot be seen from the contact points; it
// can be followed from the rolling. Nothing allocates.

#include "handrig/hand_description/hand_model.hpp"
#include "handrig/manipulation/contact_kinematics.hpp"

#include <array>

namespace handrig::manipulation {

/// What one finger contributes: its fingertip's spatial twist and its contact, all in W.
struct FingerMotion {
  bool touching{false};
  ContactKind kind{ContactKind::point_with_friction};
  /// V^s_{W,T}: the fingertip's spatial twist (v at W's origin [m/s], w [rad/s]), in W
  /// (kinematics::spatial_jacobian(chain, q) q' moved to W by Ad(g_{W,B})).
  Vec6 tip_twist_spatial_w{Vec6::Zero()};
  Vec3 contact_point_w_m{Vec3::Zero()};  ///< p_i [m], in W
  Vec3 normal_w{Vec3::UnitZ()};          ///< the object's outward normal at p_i, in W (unit)
};

struct ObjectTwistEstimate {
  bool valid{false};  ///< false when the contacts in touch do not determine the twist
  /// V^s_{W,O}: the object's spatial twist (v at W's origin [m/s], w [rad/s]), in W.
  Vec6 twist_spatial_w{Vec6::Zero()};
  /// rms of the unmatched contact velocities [m/s]: sliding that changes the distances between
  /// the contacts shows here (the rest is indistinguishable from a rigid motion of the object).
  double residual_m_s{0.0};
};

/// Least squares over the touching contacts of the rolling constraint: the object's material
/// point at p_i moves with the fingertip's, v_o + w_o x p_i = v_t + w_t x p_i (3 rows per
/// contact), plus n_i . w_o = n_i . w_t for a soft finger (no relative spin). Three contacts not on
/// one line determine the twist; fewer, or collinear ones, give valid = false.
ObjectTwistEstimate estimate_object_twist(const std::array<FingerMotion, hand_description::kFingers>& fingers) noexcept;

/// g <- exp(V^s dt) g: advances a pose g_{W,O} by a spatial twist (in W) held for dt [s].
Se3 integrate_spatial(const Se3& pose_w, const Vec6& twist_spatial_w, double dt_s) noexcept;

}  // namespace handrig::manipulation
