// The object's twist from the fingertips' twists: rigid grasps and rolling fingers (whose twists
// are written out by hand about their contact points) give back the object's twist exactly;
// two contacts or sliding are reported.
#include "handrig/manipulation/object_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace handrig::manipulation {
namespace {

// Three contacts on the equator of a sphere (R = 0.122 m) centred at c, 120 deg apart.
std::array<FingerMotion, 3> contacts(const Vec3& c, ContactKind kind) {
  std::array<FingerMotion, 3> f{};
  for (std::size_t i{0}; i < 3; ++i) {
    const double phi{2.0 * M_PI / 3.0 * static_cast<double>(i) + 0.3};
    f[i].touching = true;
    f[i].kind = kind;
    f[i].normal_w = Vec3{std::cos(phi), std::sin(phi), 0.0};
    f[i].contact_point_w_m = c + 0.122 * f[i].normal_w;
  }
  return f;
}

// A spatial twist turning about the axis w through the point p: (p x w, w).
Vec6 rotation_about(const Vec3& p, const Vec3& w) {
  const Vec3 v{p.cross(w)};
  Vec6 t;
  t.head<3>() = v;
  t.tail<3>() = w;
  return t;
}

TEST(ObjectTwist, FingersRollingOnAMovingObject_GiveBackTheObjectsTwist) {
  const Vec3 c{0.01, -0.02, 0.45};
  Vec6 v_o;
  v_o << 0.0, 0.0, 0.01, 0.0, 0.0, 0.0;
  v_o.tail<3>() = Vec3{0.05, -0.02, 0.1};
  const Vec3 about_centre{c.cross(Vec3{v_o.tail<3>()})};
  v_o.head<3>() += about_centre;  // turning about the centre while rising
  for (ContactKind kind : {ContactKind::point_with_friction, ContactKind::soft_finger}) {
    auto f{contacts(c, kind)};
    for (std::size_t i{0}; i < 3; ++i) {
      // Each tip: the object's motion plus a roll about its contact point (no spin for soft).
      Vec3 w_rel{0.3 * static_cast<double>(i + 1), -0.2, 0.1};
      if (kind == ContactKind::soft_finger) w_rel -= w_rel.dot(f[i].normal_w) * f[i].normal_w;
      f[i].tip_twist_spatial_w = v_o + rotation_about(f[i].contact_point_w_m, w_rel);
    }
    const ObjectTwistEstimate e{estimate_object_twist(f)};
    ASSERT_TRUE(e.valid);
    EXPECT_TRUE(e.twist_spatial_w.isApprox(v_o, 1e-10)) << e.twist_spatial_w.transpose();
    EXPECT_LT(e.residual_m_s, 1e-12);
  }
}

TEST(ObjectTwist, TwoContacts_DoNotDetermineTheTwist) {
  auto f{contacts(Vec3{0, 0, 0.45}, ContactKind::point_with_friction)};
  f[2].touching = false;
  EXPECT_FALSE(estimate_object_twist(f).valid);
}

TEST(ObjectTwist, SlidingContact_ShowsInTheResidual) {
  const Vec3 c{0, 0, 0.45};
  auto f{contacts(c, ContactKind::point_with_friction)};
  for (FingerMotion& m : f) m.tip_twist_spatial_w = Vec6::Zero();
  // The tip slides 3 mm/s along the equator, changing its distance to the other contacts (a slide
  // along z would look like a turn about the line through the other two, a rigid motion).
  const Vec3 n0{f[0].normal_w};
  const Vec3 east{-n0.y(), n0.x(), 0.0};
  f[0].tip_twist_spatial_w.head<3>() = 0.003 * east;
  const ObjectTwistEstimate e{estimate_object_twist(f)};
  ASSERT_TRUE(e.valid);
  EXPECT_GT(e.residual_m_s, 1e-4);
}

TEST(ObjectTwist, IntegratedOverASecond_FollowsTheObjectsOrientation) {
  // The object turns at 0.2 rad/s about z_W through its centre; fingers roll with it. Integrating
  // the estimate at 1 kHz reproduces exp(w t) exactly (the twist is constant in W).
  const Vec3 c{0, 0, 0.45};
  const Vec6 v_o{rotation_about(c, Vec3{0.0, 0.0, 0.2})};
  Se3 g{};
  g.translation = c;
  for (int k{0}; k < 1000; ++k) {
    auto f{contacts(g.translation, ContactKind::point_with_friction)};
    for (FingerMotion& m : f) m.tip_twist_spatial_w = v_o;
    const ObjectTwistEstimate e{estimate_object_twist(f)};
    ASSERT_TRUE(e.valid);
    g = integrate_spatial(g, e.twist_spatial_w, 0.001);
  }
  EXPECT_TRUE(g.rotation.isApprox(kinematics::exp_so3(Vec3{0.0, 0.0, 0.2}), 1e-10));
  EXPECT_TRUE(g.translation.isApprox(c, 1e-12));
}

}  // namespace
}  // namespace handrig::manipulation
