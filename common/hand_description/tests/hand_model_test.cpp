#include "handrig/hand_description/hand_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace handrig::hand_description {
namespace {

TEST(HandModel, HomeConfiguration_PutsEachFingertipOnItsRadiusPointingInward) {
  const HandGeometry g{};
  const HandModel hand{make_hand_model(g)};
  const FingerLinks& l{g.links};
  for (std::size_t i{0}; i < kFingers; ++i) {
    const double phi{g.base_angles_rad[i]};
    const kinematics::Se3 tip{fingertip_pose_w(hand[i], FingerJoints::Zero())};
    // By hand: radius r_b - (b + t), height h + a, approach (z_T) towards the axis, x_T down.
    const double radius{g.base_radius_m - l.forearm_m - l.wrist_to_tip_m};
    const kinematics::Vec3 outward{std::cos(phi), std::sin(phi), 0.0};
    EXPECT_TRUE(tip.translation.isApprox(radius * outward + kinematics::Vec3{0, 0, l.shoulder_height_m + l.upper_arm_m}, 1e-14));
    EXPECT_TRUE(tip.rotation.col(2).isApprox(-outward, 1e-14));
    EXPECT_TRUE(tip.rotation.col(0).isApprox(-kinematics::Vec3::UnitZ(), 1e-14));
  }
}

TEST(HandModel, WaistQuarterTurn_SwingsTheFingertipAboutTheBase) {
  const HandGeometry g{};
  const HandModel hand{make_hand_model(g)};
  FingerJoints q{FingerJoints::Zero()};
  q(0) = M_PI / 2;
  // Finger 1 (phi = 0): base at (r_b, 0, 0) facing -x; its waist turned by +90 deg about z makes
  // the arm point along -y of W: the tip at (r_b, -(b + t), h + a).
  const kinematics::Se3 tip{fingertip_pose_w(hand[1], q)};
  EXPECT_TRUE(tip.translation.isApprox(kinematics::Vec3{g.base_radius_m, -0.36, 0.56}, 1e-14));
}

TEST(HandModel, SolveGrasp_PutsFingertipsOnTheRequestedSites) {
  const HandGeometry g{};
  const HandModel hand{make_hand_model(g)};
  const kinematics::Vec3 center{0.0, 0.0, 0.56};
  const std::array<ContactSite, kFingers> sites{ContactSite{2.0 * M_PI / 3.0, 0.0}, ContactSite{0.0, -0.3},
                                                ContactSite{-2.0 * M_PI / 3.0, 0.2}};
  const auto q{solve_grasp(hand, center, 0.122, 0.02, sites, 0.0)};
  for (std::size_t i{0}; i < kFingers; ++i) {
    const kinematics::Se3 tip{fingertip_pose_w(hand[i], q[i])};
    const double lat{sites[i].latitude_rad};
    const double lon{sites[i].longitude_rad};
    const kinematics::Vec3 n{std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
    EXPECT_LT((tip.translation - (center + 0.142 * n)).norm(), 1e-9);
    EXPECT_LT((tip.rotation.col(2) + n).norm(), 1e-9);
    EXPECT_TRUE(((q[i].array() >= g.lower_limits_rad.array()) && (q[i].array() <= g.upper_limits_rad.array())).all());
  }
}

TEST(HandModel, FingerBodyJacobian_MatchesFiniteDifferences) {
  const HandModel hand{make_hand_model(HandGeometry{})};
  const FingerJoints q{(FingerJoints{} << 0.1, 0.4, -0.7, 0.2, 0.5, -0.1).finished()};
  const kinematics::Jacobian<6> jb{kinematics::body_jacobian(hand[0].chain, q)};
  const kinematics::Se3 g{kinematics::forward_kinematics(hand[0].chain, q)};
  for (int i{0}; i < 6; ++i) {
    FingerJoints qp{q};
    qp(i) += 1e-7;
    const kinematics::Vec6 vb{kinematics::log_se3(g.inverse() * kinematics::forward_kinematics(hand[0].chain, qp)) / 1e-7};
    EXPECT_LT((vb - jb.col(i)).norm(), 1e-6) << i;
  }
}

}  // namespace
}  // namespace handrig::hand_description
