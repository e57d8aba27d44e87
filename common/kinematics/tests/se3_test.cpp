#include "handrig/kinematics/se3.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace handrig::kinematics {
namespace {

TEST(Se3, ExpSo3_QuarterTurnAboutZ_MatchesHandWrittenMatrix) {
  Mat3 expected;
  expected << 0, -1, 0,  //
      1, 0, 0,           //
      0, 0, 1;
  EXPECT_TRUE(exp_so3(Vec3{0, 0, M_PI / 2}).isApprox(expected, 1e-15));
}

TEST(Se3, LogSo3_RoundTripsSmallGenericAndNearPiAngles) {
  const Vec3 cases[]{Vec3{1e-9, -2e-9, 3e-9}, Vec3{0.3, -0.2, 0.9}, Vec3{0, 0, M_PI - 1e-7},
                     Vec3{M_PI / std::sqrt(2.0), -M_PI / std::sqrt(2.0), 0} * (1.0 - 1e-9)};
  for (const Vec3& w : cases) {
    const Vec3 back{log_so3(exp_so3(w))};
    EXPECT_LT((back - w).norm(), 1e-7) << w.transpose();
  }
}

TEST(Se3, ExpSe3_RevoluteAboutOffsetAxis_MovesOriginAsByHand) {
  // A quarter turn about the z axis through (1, 0, 0): the origin, at (-1, 0, 0) from the axis,
  // goes to (0, -1, 0) from the axis, i.e. to (1, -1, 0).
  const Se3 g{exp_se3(revolute_twist(Vec3::UnitZ(), Vec3{1, 0, 0}) * (M_PI / 2))};
  EXPECT_TRUE(g.apply(Vec3::Zero()).isApprox(Vec3{1, -1, 0}, 1e-15));
  EXPECT_TRUE(g.rotation.isApprox(exp_so3(Vec3{0, 0, M_PI / 2}), 1e-15));
}

TEST(Se3, LogSe3_InvertsExpSe3) {
  Vec6 xi;
  xi << 0.1, -0.4, 0.25, 0.7, -0.3, 1.1;
  EXPECT_LT((log_se3(exp_se3(xi)) - xi).norm(), 1e-12);
  Vec6 tiny{xi * 1e-8};
  EXPECT_LT((log_se3(exp_se3(tiny)) - tiny).norm(), 1e-20);
}

TEST(Se3, Adjoint_ConjugatesTwistMatrices) {
  // Ad_g xi corresponds to g xi^ g^-1 (definition of the adjoint).
  const Se3 g{exp_se3((Vec6{} << 0.3, 0.1, -0.2, 0.4, 0.5, -0.6).finished())};
  const Vec6 xi{(Vec6{} << 1.0, -2.0, 0.5, 0.2, 0.1, 0.3).finished()};
  auto twist_matrix = [](const Vec6& x) {
    Eigen::Matrix4d m{Eigen::Matrix4d::Zero()};
    m.topLeftCorner<3, 3>() = hat(x.tail<3>());
    m.topRightCorner<3, 1>() = x.head<3>();
    return m;
  };
  const Eigen::Matrix4d conj{g.matrix() * twist_matrix(xi) * g.inverse().matrix()};
  EXPECT_TRUE(twist_matrix(adjoint(g) * xi).isApprox(conj, 1e-14));
  EXPECT_TRUE((adjoint_inverse(g) * adjoint(g)).isApprox(Mat6::Identity(), 1e-14));
}

}  // namespace
}  // namespace handrig::kinematics
