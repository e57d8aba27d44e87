// The finger's body Jacobian against finite differences of forward kinematics, and the damped
// least-squares mapping with its limits against hand-derived expectations.
#include "handrig/manipulation/joint_mapping.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

namespace handrig::manipulation {
namespace {

hand_description::FingerChain finger_chain() { return hand_description::make_hand_model(hand_description::HandGeometry{})[0].chain; }

const FingerJoints kBent{(FingerJoints{} << 0.1, 0.3, -0.4, 0.2, 0.6, -0.1).finished()};

TEST(FingerJacobian, BodyJacobian_MatchesFiniteDifferencesOfForwardKinematics) {
  const hand_description::FingerChain chain{finger_chain()};
  const kinematics::Jacobian<6> jb{kinematics::body_jacobian(chain, kBent)};
  const Se3 g0{kinematics::forward_kinematics(chain, kBent)};
  const double h{1e-6};
  for (int j{0}; j < 6; ++j) {
    FingerJoints dq{FingerJoints::Zero()};
    dq(j) = h;
    const Vec6 col{(kinematics::log_se3(g0.inverse() * kinematics::forward_kinematics(chain, FingerJoints{kBent + dq})) -
                    kinematics::log_se3(g0.inverse() * kinematics::forward_kinematics(chain, FingerJoints{kBent - dq}))) /
                   (2 * h)};
    EXPECT_TRUE(col.isApprox(jb.col(j), 1e-7)) << "joint " << j << ": " << col.transpose();
  }
  // And the spatial Jacobian is Ad(g) J_b.
  EXPECT_TRUE(kinematics::spatial_jacobian(chain, kBent).isApprox(kinematics::adjoint(g0) * jb, 1e-12));
}

TEST(JointMapping, RegularConfiguration_ReproducesTheTwistExactly) {
  const hand_description::FingerChain chain{finger_chain()};
  Vec6 v;
  v << 0.01, -0.005, 0.002, 0.02, 0.01, -0.03;
  const JointMappingConfig cfg{};
  const JointCommand c{map_fingertip_twist(chain, kBent, kBent, v, CommandMode::velocity, cfg)};
  ASSERT_GT(c.min_singular_value, cfg.singular_value_threshold);
  EXPECT_EQ(c.damping, 0.0);
  EXPECT_TRUE((kinematics::body_jacobian(chain, kBent) * c.velocity_rad_s).isApprox(v, 1e-10));
  EXPECT_EQ(c.velocity_clamps, 0);
  EXPECT_EQ(c.position_clamps, 0);
  EXPECT_TRUE(c.position_rad.isApprox(kBent + cfg.cycle_s * c.velocity_rad_s, 1e-15));
}

// The damping as the mapping once always computed it: the smallest eigenvalue of J_b J_b^T from
// the symmetric eigensolver. The mapping now skips the eigensolver where a Cholesky factorization
// proves sigma_min well above the threshold; its commands must be these, bit for bit.
FingerJoints reference_velocity(const kinematics::Jacobian<6>& jb, const Vec6& v, const JointMappingConfig& cfg,
                                double& damping) {
  const Mat6 jjt{jb * jb.transpose()};
  const Eigen::SelfAdjointEigenSolver<Mat6> eig{jjt, Eigen::EigenvaluesOnly};
  const double sigma{std::sqrt(std::max(eig.eigenvalues()(0), 0.0))};
  double lambda2{0.0};
  if (sigma < cfg.singular_value_threshold) {
    const double ratio{sigma / cfg.singular_value_threshold};
    lambda2 = cfg.max_damping * cfg.max_damping * (1.0 - ratio * ratio);
  }
  damping = std::sqrt(lambda2);
  const Mat6 damped{jjt + lambda2 * Mat6::Identity()};
  return jb.transpose() * damped.ldlt().solve(v);
}

TEST(JointMapping, AnyConfiguration_SameCommandAsTheEigensolverAlone) {
  const hand_description::FingerChain chain{finger_chain()};
  JointMappingConfig cfg{};
  cfg.velocity_limit_rad_s = FingerJoints::Constant(1e6);  // compare the unclamped mapping
  std::mt19937_64 rng{11};
  std::uniform_real_distribution<double> angle{-0.5, 0.5};
  std::uniform_real_distribution<double> speed{-0.05, 0.05};
  int damped{0};
  int undamped{0};
  for (int trial{0}; trial < 2000; ++trial) {
    FingerJoints q{kBent};
    // Half of them near the wrist singularity (q5 -> 0), where sigma_min crosses the threshold.
    for (int j{0}; j < 6; ++j) q(j) += angle(rng);
    if (trial % 2 == 0) q(4) = 0.02 * angle(rng);
    Vec6 v;
    for (int j{0}; j < 6; ++j) v(j) = speed(rng);
    const JointCommand c{map_fingertip_twist(chain, q, q, v, CommandMode::velocity, cfg)};
    double damping{0.0};
    const FingerJoints expected{reference_velocity(kinematics::body_jacobian(chain, q), v, cfg, damping)};
    ASSERT_TRUE(c.velocity_rad_s == expected) << "trial " << trial;
    ASSERT_EQ(c.damping, damping) << "trial " << trial;
    // The value where it damps, a bound not below the threshold where it does not.
    if (damping > 0.0) ASSERT_LT(c.min_singular_value, cfg.singular_value_threshold);
    else ASSERT_GE(c.min_singular_value, cfg.singular_value_threshold);
    (damping > 0.0 ? damped : undamped) += 1;
  }
  // Both sides of the threshold were tried.
  EXPECT_GT(damped, 100);
  EXPECT_GT(undamped, 100);
}

TEST(JointMapping, WristSingularity_DampsAndStaysBounded) {
  // q = 0: joints 4 and 6 coaxial, sigma_min(J_b) = 0. A twist about the lost direction must not
  // blow up: |q'| <= |V| / (2 lambda_max) (the DLS bound sigma / (sigma^2 + lambda^2) <= 1/(2 lambda)).
  const hand_description::FingerChain chain{finger_chain()};
  Vec6 v;
  v << 0.0, 0.0, 0.0, 0.0, 0.05, 0.0;
  JointMappingConfig cfg{};
  cfg.velocity_limit_rad_s = FingerJoints::Constant(100.0);
  const JointCommand c{map_fingertip_twist(chain, FingerJoints::Zero(), FingerJoints::Zero(), v,
                                           CommandMode::velocity, cfg)};
  EXPECT_LT(c.min_singular_value, 1e-6);
  EXPECT_NEAR(c.damping, cfg.max_damping, 1e-6);
  EXPECT_TRUE(c.velocity_rad_s.allFinite());
  EXPECT_LE(c.velocity_rad_s.norm(), v.norm() / (2 * cfg.max_damping) + 1e-12);
}

TEST(JointMapping, FastTwist_ScaledToTheVelocityLimitKeepingDirection) {
  const hand_description::FingerChain chain{finger_chain()};
  Vec6 v;
  v << 2.0, 0.0, 0.0, 0.0, 0.0, 0.0;  // 2 m/s: far beyond 2 rad/s joints
  const JointMappingConfig cfg{};
  const JointCommand unlimited{[&] {
    JointMappingConfig big{cfg};
    big.velocity_limit_rad_s = FingerJoints::Constant(1e9);
    return map_fingertip_twist(chain, kBent, kBent, v, CommandMode::velocity, big);
  }()};
  const JointCommand c{map_fingertip_twist(chain, kBent, kBent, v, CommandMode::velocity, cfg)};
  EXPECT_GT(c.velocity_clamps, 0);
  EXPECT_NEAR(c.velocity_rad_s.cwiseAbs().maxCoeff(), 2.0, 1e-12);
  const double scale{2.0 / unlimited.velocity_rad_s.cwiseAbs().maxCoeff()};
  EXPECT_TRUE(c.velocity_rad_s.isApprox(scale * unlimited.velocity_rad_s, 1e-12));
}

TEST(JointMapping, SetPointAtTheUpperLimit_HeldThereAndCounted) {
  const hand_description::FingerChain chain{finger_chain()};
  JointMappingConfig cfg{};
  FingerJoints q{kBent};
  q(1) = chain.upper_limits(1) - cfg.limit_margin_rad;  // shoulder at its limit (less the margin)
  // A twist that needs the shoulder to go further up: the shoulder's own column.
  const Vec6 v{kinematics::body_jacobian(chain, q).col(1) * 0.5};
  for (CommandMode mode : {CommandMode::velocity, CommandMode::position}) {
    const JointCommand c{map_fingertip_twist(chain, q, q, v, mode, cfg)};
    EXPECT_EQ(c.position_clamps, 1);
    EXPECT_NEAR(c.velocity_rad_s(1), 0.0, 1e-12);
    EXPECT_NEAR(c.position_rad(1), chain.upper_limits(1) - cfg.limit_margin_rad, 1e-15);
  }
}

TEST(JointMapping, PositionMode_IntegratesFromThePreviousSetPoint) {
  const hand_description::FingerChain chain{finger_chain()};
  const JointMappingConfig cfg{};
  Vec6 v;
  v << 0.0, 0.0, 0.01, 0.0, 0.0, 0.0;
  const FingerJoints setpoint{kBent + FingerJoints::Constant(0.001)};
  const JointCommand c{map_fingertip_twist(chain, kBent, setpoint, v, CommandMode::position, cfg)};
  EXPECT_TRUE(c.position_rad.isApprox(setpoint + cfg.cycle_s * c.velocity_rad_s, 1e-15));
}

TEST(JointMappingConfig, BadCycle_ThrowsNamingTheField) {
  JointMappingConfig cfg{};
  cfg.cycle_s = 0.0;
  try {
    validate(cfg);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string{e.what()}.find("cycle_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace handrig::manipulation
