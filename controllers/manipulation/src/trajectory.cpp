#include "handrig/manipulation/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace handrig::manipulation {
namespace {

constexpr double kPi{std::numbers::pi};

double wrap(double angle) noexcept { return std::remainder(angle, 2.0 * kPi); }

}  // namespace

double TimeLaw::position(double t_s) const noexcept {
  const double x{std::clamp(t_s / duration_s, 0.0, 1.0)};
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

double TimeLaw::rate(double t_s) const noexcept {
  const double x{std::clamp(t_s / duration_s, 0.0, 1.0)};
  return 30.0 * x * x * (1.0 - x) * (1.0 - x) / duration_s;
}

double TimeLaw::acceleration(double t_s) const noexcept {
  const double x{std::clamp(t_s / duration_s, 0.0, 1.0)};
  return 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (duration_s * duration_s);
}

ObjectTrajectory::ObjectTrajectory(const Se3& start_w, const Vec6& unit_twist_w, double amount, double duration_s)
    : start_w_{start_w}, twist_w_{unit_twist_w}, amount_{amount}, law_{duration_s} {
  if (!(duration_s > 0.0)) throw std::invalid_argument{"ObjectTrajectory: duration_s must be > 0"};
  if (!(unit_twist_w.norm() > 0.0) || !unit_twist_w.allFinite())
    throw std::invalid_argument{"ObjectTrajectory: unit_twist_w must be finite and non-zero"};
  if (!std::isfinite(amount)) throw std::invalid_argument{"ObjectTrajectory: amount must be finite"};
}

ObjectReference ObjectTrajectory::at(double t_s) const noexcept {
  ObjectReference r{};
  r.pose_w = kinematics::exp_se3(twist_w_ * (amount_ * law_.position(t_s))) * start_w_;
  r.twist_spatial_w = twist_w_ * (amount_ * law_.rate(t_s));
  r.twist_body_o = kinematics::adjoint_inverse(r.pose_w) * r.twist_spatial_w;
  return r;
}

ObjectTrajectory paper_lift(const Se3& start_w, double duration_s) {
  Vec6 z{Vec6::Zero()};
  z(2) = 1.0;
  return ObjectTrajectory{start_w, z, 0.1, duration_s};
}

ContactPlan::ContactPlan(const std::array<ContactCoordinates, hand_description::kFingers>& start,
                         const std::array<Vec2, hand_description::kFingers>& alpha_o_goal, double duration_s)
    : law_{duration_s} {
  if (!(duration_s > 0.0)) throw std::invalid_argument{"ContactPlan: duration_s must be > 0"};
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    if (!start[i].alpha_o.allFinite() || !std::isfinite(start[i].psi_rad) || !alpha_o_goal[i].allFinite())
      throw std::invalid_argument{"ContactPlan: finger " + std::to_string(i) + " has a non-finite coordinate"};
    start_[i] = start[i].alpha_o;
    goal_[i] = alpha_o_goal[i];
    psi_[i] = start[i].psi_rad;
  }
}

ContactPlan ContactPlan::hold(const std::array<ContactCoordinates, hand_description::kFingers>& start) {
  std::array<Vec2, hand_description::kFingers> goal{};
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) goal[i] = start[i].alpha_o;
  return ContactPlan{start, goal, 1.0};
}

ContactPlanPoint ContactPlan::at(std::size_t finger, double t_s) const noexcept {
  const std::size_t i{std::min(finger, hand_description::kFingers - 1)};
  ContactPlanPoint p{};
  const Vec2 delta{goal_[i] - start_[i]};
  p.alpha_o = start_[i] + law_.position(t_s) * delta;
  p.alpha_o_dot = law_.rate(t_s) * delta;
  p.psi_rad = psi_[i];
  p.psi_dot = 0.0;
  return p;
}

std::array<Vec2, hand_description::kFingers> symmetric_equator_goals(const std::array<Vec2, hand_description::kFingers>& alpha_o_start,
                                                          double first_longitude_rad) {
  constexpr double third{2.0 * kPi / 3.0};
  std::array<Vec2, hand_description::kFingers> goal{};
  const double v0{alpha_o_start[0](1)};
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    const double relative{wrap(alpha_o_start[i](1) - v0)};
    const double n{std::round(relative / third)};
    // Unwrapped next to the start longitude.
    const double target{first_longitude_rad + n * third};
    goal[i] = Vec2{0.0, alpha_o_start[i](1) + wrap(target - alpha_o_start[i](1))};
  }
  return goal;
}

std::array<Vec2, hand_description::kFingers> symmetric_equator_goals(const std::array<Vec2, hand_description::kFingers>& alpha_o_start) {
  constexpr double third{2.0 * kPi / 3.0};
  const double v0{alpha_o_start[0](1)};
  double mean_offset{0.0};
  for (std::size_t i{0}; i < hand_description::kFingers; ++i) {
    const double relative{wrap(alpha_o_start[i](1) - v0)};
    mean_offset += relative - std::round(relative / third) * third;
  }
  mean_offset /= static_cast<double>(hand_description::kFingers);
  return symmetric_equator_goals(alpha_o_start, v0 + mean_offset);
}

std::array<Vec2, hand_description::kFingers> paper_experiment_contacts() {
  return {Vec2{0.0, (5.0 / 6.0 + 1.0 / 100.0) * kPi}, Vec2{0.0, (-0.5 - 1.0 / 40.0) * kPi},
          Vec2{0.0, (1.0 / 6.0 + 1.0 / 40.0) * kPi}};
}

}  // namespace handrig::manipulation
