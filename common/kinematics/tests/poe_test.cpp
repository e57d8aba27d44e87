#include "handrig/kinematics/poe.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace handrig::kinematics {
namespace {

// A planar two-link arm: revolute joints about z at the origin and at (l1, 0, 0), tool at the tip.
PoeChain<2> planar_arm(double l1, double l2) {
  PoeChain<2> chain{};
  chain.twists = {revolute_twist(Vec3::UnitZ(), Vec3::Zero()),
                  revolute_twist(Vec3::UnitZ(), Vec3{l1, 0, 0})};
  chain.home.translation = Vec3{l1 + l2, 0, 0};
  return chain;
}

// An anthropomorphic 6R arm written independently of the plant's finger model: waist (z), shoulder
// and elbow (y), and a roll-pitch-roll wrist.
PoeChain<6> elbow_arm() {
  constexpr double h{0.3};
  constexpr double a{0.26};
  constexpr double b{0.26};
  constexpr double t{0.1};
  PoeChain<6> chain{};
  chain.twists = {revolute_twist(Vec3::UnitZ(), Vec3::Zero()),
                  revolute_twist(Vec3::UnitY(), Vec3{0, 0, h}),
                  revolute_twist(Vec3::UnitY(), Vec3{0, 0, h + a}),
                  revolute_twist(Vec3::UnitX(), Vec3{b, 0, h + a}),
                  revolute_twist(Vec3::UnitY(), Vec3{b, 0, h + a}),
                  revolute_twist(Vec3::UnitX(), Vec3{b, 0, h + a})};
  chain.home.translation = Vec3{b + t, 0, h + a};
  return chain;
}

TEST(PoeForwardKinematics, PlanarArm_MatchesTrigonometry) {
  const double l1{0.4};
  const double l2{0.25};
  const JointVector<2> q{0.3, -1.1};
  const Se3 g{forward_kinematics(planar_arm(l1, l2), q)};
  const Vec3 expected{l1 * std::cos(q(0)) + l2 * std::cos(q(0) + q(1)),
                      l1 * std::sin(q(0)) + l2 * std::sin(q(0) + q(1)), 0.0};
  EXPECT_TRUE(g.translation.isApprox(expected, 1e-15));
  EXPECT_TRUE(g.rotation.isApprox(exp_so3(Vec3{0, 0, q(0) + q(1)}), 1e-15));
}

TEST(PoeForwardKinematics, ElbowArm_ElbowUpQuarterTurn_MatchesHandComputation) {
  // Rotating the elbow (axis +y through (0,0,h+a)) by -pi/2 turns the forearm, which points along
  // +x, to point along +z: the tool goes from (b+t, 0, h+a) to (0, 0, h+a+b+t), and the tool's
  // x axis to +z.
  JointVector<6> q{JointVector<6>::Zero()};
  q(2) = -M_PI / 2;
  const Se3 g{forward_kinematics(elbow_arm(), q)};
  EXPECT_TRUE(g.translation.isApprox(Vec3{0, 0, 0.3 + 0.26 + 0.26 + 0.1}, 1e-14));
  EXPECT_TRUE((g.rotation * Vec3::UnitX()).isApprox(Vec3::UnitZ(), 1e-14));
  // Then the waist by +pi/2 leaves the tool on the z axis but turns its y axis to -x.
  q(0) = M_PI / 2;
  const Se3 g2{forward_kinematics(elbow_arm(), q)};
  EXPECT_NEAR((g2.translation - g.translation).norm(), 0.0, 1e-14);
  EXPECT_TRUE((g2.rotation * Vec3::UnitY()).isApprox(-Vec3::UnitX(), 1e-14));
}

TEST(PoeJacobians, RandomConfigurations_MatchCentralFiniteDifferences) {
  const PoeChain<6> chain{elbow_arm()};
  std::mt19937_64 rng{42};
  std::uniform_real_distribution<double> angle{-2.0, 2.0};
  constexpr double h{1e-6};
  for (int trial{0}; trial < 20; ++trial) {
    JointVector<6> q;
    for (int i{0}; i < 6; ++i) q(i) = angle(rng);
    const Se3 g{forward_kinematics(chain, q)};
    const Jacobian<6> js{spatial_jacobian(chain, q)};
    const Jacobian<6> jb{body_jacobian(chain, q)};
    for (int i{0}; i < 6; ++i) {
      JointVector<6> qp{q};
      JointVector<6> qm{q};
      qp(i) += h;
      qm(i) -= h;
      const Se3 gp{forward_kinematics(chain, qp)};
      const Se3 gm{forward_kinematics(chain, qm)};
      // Spatial velocity: (g_dot g^-1)^vee; body velocity: (g^-1 g_dot)^vee.
      const Vec6 vs{(log_se3(gp * g.inverse()) - log_se3(gm * g.inverse())) / (2 * h)};
      const Vec6 vb{(log_se3(g.inverse() * gp) - log_se3(g.inverse() * gm)) / (2 * h)};
      EXPECT_LT((js.col(i) - vs).norm(), 1e-8) << "trial " << trial << " joint " << i;
      EXPECT_LT((jb.col(i) - vb).norm(), 1e-8) << "trial " << trial << " joint " << i;
    }
  }
}

// The one-pass pose and Jacobian are the two separate functions' values bit for bit (the control
// cycle and the plant use it in their place, and their runs must not change by a digit).
TEST(PoePoseAndJacobian, RandomConfigurations_EqualForwardKinematicsAndJacobiansBitForBit) {
  const PoeChain<6> chain{elbow_arm()};
  std::mt19937_64 rng{7};
  std::uniform_real_distribution<double> angle{-3.0, 3.0};
  for (int trial{0}; trial < 200; ++trial) {
    JointVector<6> q;
    for (int i{0}; i < 6; ++i) q(i) = angle(rng);
    if (trial % 10 == 0) q(trial % 6) = 1e-7;  // an exponential's small-angle branch
    const PoseAndJacobian<6> k{pose_and_spatial_jacobian(chain, q)};
    const Se3 g{forward_kinematics(chain, q)};
    const Jacobian<6> js{spatial_jacobian(chain, q)};
    const Jacobian<6> jb{adjoint_inverse(g) * js};
    EXPECT_TRUE(k.pose.rotation == g.rotation) << "trial " << trial;
    EXPECT_TRUE(k.pose.translation == g.translation) << "trial " << trial;
    EXPECT_TRUE(k.spatial_jacobian == js) << "trial " << trial;
    EXPECT_TRUE(body_jacobian(k) == jb) << "trial " << trial;
    EXPECT_TRUE(body_jacobian(chain, q) == jb) << "trial " << trial;
  }
}

TEST(PoeInverseKinematics, ReachablePose_RecoversAPoseWithinTolerance) {
  const PoeChain<6> chain{elbow_arm()};
  const JointVector<6> q_true{(JointVector<6>{} << 0.2, 0.3, -1.2, 0.4, 0.5, -0.3).finished()};
  const Se3 target{forward_kinematics(chain, q_true)};
  JointVector<6> q{(JointVector<6>{} << 0.0, 0.1, -1.0, 0.1, 0.3, 0.0).finished()};
  const IkResult r{inverse_kinematics(chain, target, q)};
  ASSERT_TRUE(r.converged);
  const Se3 g{forward_kinematics(chain, q)};
  EXPECT_LT((g.translation - target.translation).norm(), 1e-9);
  EXPECT_LT(log_so3(g.rotation.transpose() * target.rotation).norm(), 1e-9);
}

}  // namespace
}  // namespace handrig::kinematics
