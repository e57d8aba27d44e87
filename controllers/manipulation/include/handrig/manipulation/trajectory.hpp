#pragma once
// The references of the manipulation controller: the object's motion along a screw with a smooth
// time law (the paper's experiments: 100 mm along the spatial z axis in 10 s, or in 7 s), and
// contact-coordinate plans that roll the fingers to new places on the object (the paper's second
// experiment: to three symmetric points of the great circle u_o = 0, psi constant).
// All evaluation is allocation-free; constructors throw std::invalid_argument on bad input.

#include "handrig/hand_description/hand_model.hpp"
#include "handrig/manipulation/contact_kinematics.hpp"

#include <array>

namespace handrig::manipulation {

/// The quintic time law s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / T clamped to [0, 1]:
/// s runs from 0 to 1 with zero velocity and acceleration at both ends.
struct TimeLaw {
  double duration_s{1.0};
  [[nodiscard]] double position(double t_s) const noexcept;      ///< s [1]
  [[nodiscard]] double rate(double t_s) const noexcept;          ///< ds/dt [1/s]
  [[nodiscard]] double acceleration(double t_s) const noexcept;  ///< d2s/dt2 [1/s^2]
};

/// The object's reference at one instant.
struct ObjectReference {
  Se3 pose_w{};                          ///< g_W,O^d(t)
  Vec6 twist_spatial_w{Vec6::Zero()};    ///< V^s_{W,O}: (v, w) [m/s, rad/s] in W, v at W's origin
  Vec6 twist_body_o{Vec6::Zero()};       ///< V^b_{W,O} = Ad(g^-1) V^s [m/s, rad/s], in O (the V^d_Po of (53))
};

/// g_W,O^d(t) = exp(xi^ theta(t)) g_W,O(0), theta(t) = amount * s(t), for a unit spatial twist xi
/// (in W; (0,0,1,0,0,0) is a translation along z_W, amount in metres; a twist with |w| = 1 turns
/// `amount` radians). Holds its end pose after the duration.
class ObjectTrajectory {
 public:
  /// Throws unless duration_s > 0 and the twist is non-zero.
  ObjectTrajectory(const Se3& start_w, const Vec6& unit_twist_w, double amount, double duration_s);
  [[nodiscard]] ObjectReference at(double t_s) const noexcept;
  [[nodiscard]] double duration_s() const noexcept { return law_.duration_s; }

 private:
  Se3 start_w_{};
  Vec6 twist_w_{Vec6::Zero()};
  double amount_{0.0};
  TimeLaw law_{};
};

/// The paper's first experiment: 0.1 m along z_W in 10 s. `duration_s` = 7 gives the second
/// ("the same motion but stops in 7 s", read as the same 100 mm completed in 7 s).
ObjectTrajectory paper_lift(const Se3& start_w, double duration_s = 10.0);

/// The planned contact on one finger at one instant: the object-side coordinates and the contact
/// angle, with their rates (the eta'^d of (53) is (alpha_o_dot, implied alpha_f', psi_dot)).
struct ContactPlanPoint {
  Vec2 alpha_o{Vec2::Zero()};      ///< alpha_o^d [rad]
  Vec2 alpha_o_dot{Vec2::Zero()};  ///< [rad/s]
  double psi_rad{0.0};             ///< psi^d [rad]
  double psi_dot{0.0};             ///< [rad/s]
};

/// Straight lines in the object's chart from each finger's start alpha_o to its goal, on the
/// quintic time law, psi held at its start value (psi' = 0). A plan whose goal equals its start
/// holds the contacts (eta'^d = 0).
class ContactPlan {
 public:
  /// Throws unless duration_s > 0 and every coordinate is finite.
  ContactPlan(const std::array<ContactCoordinates, hand_description::kFingers>& start,
              const std::array<Vec2, hand_description::kFingers>& alpha_o_goal, double duration_s);
  /// A plan that keeps the contacts where they are.
  static ContactPlan hold(const std::array<ContactCoordinates, hand_description::kFingers>& start);
  [[nodiscard]] ContactPlanPoint at(std::size_t finger, double t_s) const noexcept;

 private:
  std::array<Vec2, hand_description::kFingers> start_{};
  std::array<Vec2, hand_description::kFingers> goal_{};
  std::array<double, hand_description::kFingers> psi_{};
  TimeLaw law_{};
};

/// Three points 2pi/3 apart on the great circle u_o = 0, each the nearest such point to a finger's
/// start longitude: finger 0 goes to `first_longitude_rad`, fingers 1 and 2 to it plus the
/// multiple of 2pi/3 nearest their start (returned unwrapped, so the plan rolls the short way).
std::array<Vec2, hand_description::kFingers> symmetric_equator_goals(const std::array<Vec2, hand_description::kFingers>& alpha_o_start,
                                                          double first_longitude_rad);
/// The same with the first longitude that minimises the sum of squared longitude changes.
std::array<Vec2, hand_description::kFingers> symmetric_equator_goals(const std::array<Vec2, hand_description::kFingers>& alpha_o_start);

/// The paper's first experiment's contacts: alpha_o1 = (0, (5/6 + 1/100) pi),
/// alpha_o2 = (0, (-1/2 - 1/40) pi), alpha_o3 = (0, (1/6 + 1/40) pi).
std::array<Vec2, hand_description::kFingers> paper_experiment_contacts();

}  // namespace handrig::manipulation
