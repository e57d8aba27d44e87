// The time law's closed form, the object trajectory against finite differences and the paper's
// numbers, and the contact plans of the paper's second experiment.
#include "handrig/manipulation/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace handrig::manipulation {
namespace {

constexpr double kPi{std::numbers::pi};

TEST(TimeLaw, Quintic_EndpointsMidpointAndDerivatives) {
  const TimeLaw law{10.0};
  EXPECT_EQ(law.position(0.0), 0.0);
  EXPECT_EQ(law.position(10.0), 1.0);
  EXPECT_EQ(law.position(12.0), 1.0);
  EXPECT_NEAR(law.position(5.0), 0.5, 1e-15);
  EXPECT_NEAR(law.rate(5.0), 30.0 / 16.0 / 10.0, 1e-15);  // 30 (1/2)^2 (1/2)^2 / T
  EXPECT_EQ(law.rate(0.0), 0.0);
  EXPECT_EQ(law.rate(10.0), 0.0);
  const double h{1e-5};
  for (double t : {1.3, 4.0, 8.7}) {
    EXPECT_NEAR((law.position(t + h) - law.position(t - h)) / (2 * h), law.rate(t), 1e-9);
    EXPECT_NEAR((law.rate(t + h) - law.rate(t - h)) / (2 * h), law.acceleration(t), 1e-9);
  }
}

TEST(ObjectTrajectory, PaperLift_100mmAlongZInTenSeconds) {
  Se3 start{};
  start.rotation = kinematics::exp_so3(Vec3{0.0, 0.0, -kPi / 6});
  start.translation = Vec3{0.0, 0.0, 0.56};
  const ObjectTrajectory traj{paper_lift(start)};
  EXPECT_TRUE(traj.at(10.0).pose_w.translation.isApprox(Vec3{0.0, 0.0, 0.66}, 1e-14));
  EXPECT_TRUE(traj.at(5.0).pose_w.translation.isApprox(Vec3{0.0, 0.0, 0.61}, 1e-14));
  EXPECT_TRUE(traj.at(7.0).pose_w.rotation.isApprox(start.rotation, 1e-14));
  // Spatial twist (0, 0, 0.1 s', 0, 0, 0); body twist R^T of it (the translation is along z_W,
  // the object is turned about z_W: z_O = z_W, so the body twist is along z_O too).
  const ObjectReference r{traj.at(3.0)};
  const double speed{0.1 * TimeLaw{10.0}.rate(3.0)};
  EXPECT_TRUE(r.twist_spatial_w.isApprox((Vec6{} << 0, 0, speed, 0, 0, 0).finished(), 1e-14));
  EXPECT_TRUE(r.twist_body_o.isApprox((Vec6{} << 0, 0, speed, 0, 0, 0).finished(), 1e-14));
  // Seven-second variant: done at 7 s.
  EXPECT_NEAR(paper_lift(start, 7.0).at(7.0).pose_w.translation.z(), 0.66, 1e-14);
}

TEST(ObjectTrajectory, Screw_BodyTwistMatchesFiniteDifferences) {
  Vec6 xi;
  xi << 0.1, 0.0, 0.2, 0.0, 0.6, 0.8;  // |w| = 1: a screw
  const Se3 start{kinematics::exp_se3((Vec6{} << 0.0, 0.1, 0.5, 0.3, 0.0, 0.2).finished())};
  const ObjectTrajectory traj{start, xi, 0.5, 4.0};
  const double t{1.7};
  const double h{1e-6};
  const Se3 g{traj.at(t).pose_w};
  const Vec6 fd{(kinematics::log_se3(g.inverse() * traj.at(t + h).pose_w) - kinematics::log_se3(g.inverse() * traj.at(t - h).pose_w)) /
                (2 * h)};
  EXPECT_TRUE(fd.isApprox(traj.at(t).twist_body_o, 1e-7));
}

TEST(ContactPlan, PaperContacts_LieOnTheEquatorAtTheGivenLongitudes) {
  const auto a{paper_experiment_contacts()};
  EXPECT_EQ(a[0](0), 0.0);
  EXPECT_NEAR(a[0](1), 2.649409, 1e-6);   // (5/6 + 1/100) pi = 151.8 deg
  EXPECT_NEAR(a[1](1), -1.649336, 1e-6);  // (-1/2 - 1/40) pi = -94.5 deg
  EXPECT_NEAR(a[2](1), 0.602139, 1e-6);   // (1/6 + 1/40) pi = 34.5 deg
}

TEST(ContactPlan, SymmetricGoals_ThreePointsTwoPiOverThreeApartNearTheStarts) {
  const auto start{paper_experiment_contacts()};
  const auto given{symmetric_equator_goals(start, 5.0 * kPi / 6.0)};
  EXPECT_NEAR(given[0](1), 5.0 * kPi / 6.0, 1e-15);
  EXPECT_NEAR(given[1](1), -kPi / 2.0, 1e-14);
  EXPECT_NEAR(given[2](1), kPi / 6.0, 1e-14);
  // Least squares by hand: offsets from 2pi/3 spacing relative to finger 1 are 0, -0.035 pi and
  // +0.015 pi; their mean -0.02/3 pi puts finger 1 at 0.83667 pi.
  const auto best{symmetric_equator_goals(start)};
  EXPECT_NEAR(best[0](1), (0.843333333333 - 0.02 / 3.0) * kPi, 1e-9);
  EXPECT_NEAR(best[1](1), (0.843333333333 - 0.02 / 3.0 - 4.0 / 3.0) * kPi, 1e-9);
  EXPECT_NEAR(best[2](1), (0.843333333333 - 0.02 / 3.0 - 2.0 / 3.0) * kPi, 1e-9);
  for (const Vec2& g : best) EXPECT_EQ(g(0), 0.0);
}

TEST(ContactPlan, Regrasp_FollowsTheTimeLawWithPsiConstant) {
  std::array<ContactCoordinates, 3> start{};
  const auto a{paper_experiment_contacts()};
  for (std::size_t i{0}; i < 3; ++i) start[i] = ContactCoordinates{a[i], Vec2::Zero(), 0.1 * static_cast<double>(i)};
  const auto goal{symmetric_equator_goals(a, 5.0 * kPi / 6.0)};
  const ContactPlan plan{start, goal, 7.0};
  for (std::size_t i{0}; i < 3; ++i) {
    EXPECT_TRUE(plan.at(i, 0.0).alpha_o.isApprox(a[i], 1e-15));
    EXPECT_TRUE(plan.at(i, 7.0).alpha_o.isApprox(goal[i], 1e-15));
    EXPECT_NEAR(plan.at(i, 3.5).alpha_o(1), 0.5 * (a[i](1) + goal[i](1)), 1e-15);
    EXPECT_NEAR(plan.at(i, 3.5).alpha_o_dot(1), (goal[i](1) - a[i](1)) * 30.0 / 16.0 / 7.0, 1e-15);
    EXPECT_EQ(plan.at(i, 2.0).psi_rad, start[i].psi_rad);
    EXPECT_EQ(plan.at(i, 2.0).psi_dot, 0.0);
  }
  const ContactPlan hold{ContactPlan::hold(start)};
  EXPECT_EQ(hold.at(1, 0.5).alpha_o_dot.norm(), 0.0);
  EXPECT_THROW((ContactPlan{start, goal, 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace handrig::manipulation
