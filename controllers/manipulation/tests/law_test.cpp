// The adjoint maps with hand-derived answers, the composition behind law (53) against finite
// differences of the composed motion, and (53)'s rolling and compliance terms moving the contact
// as planned.
#include "handrig/manipulation/contact_kinematics.hpp"
#include "handrig/kinematics/se3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace handrig::manipulation {
namespace {

constexpr double kR{0.122};
constexpr double kRf{0.02};

// (g(t+h) g(t-h)^-1 ... ) : body velocity of g(t) by central differences of log(g(t)^-1 g(t+-h)).
template <class Path>
Vec6 body_velocity_fd(const Path& g, double t, double h = 1e-6) {
  const Se3 g0{g(t)};
  return (kinematics::log_se3(g0.inverse() * g(t + h)) - kinematics::log_se3(g0.inverse() * g(t - h))) / (2 * h);
}

TEST(Adjoint, PureTranslationAndQuarterTurn_MatchHandDerivedBlocks) {
  Se3 g{};
  g.translation = Vec3{1.0, 2.0, 3.0};
  Mat6 expected{Mat6::Identity()};
  // [I, p^; 0, I], p^ = [0 -3 2; 3 0 -1; -2 1 0].
  expected.topRightCorner<3, 3>() << 0, -3, 2, 3, 0, -1, -2, 1, 0;
  EXPECT_TRUE(kinematics::adjoint(g).isApprox(expected, 1e-15));
  Se3 r{};
  r.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // Rz(90 deg)
  Vec6 v;
  v << 1, 0, 0, 0, 1, 0;  // x velocity, y spin
  Vec6 rv;
  rv << 0, 1, 0, -1, 0, 0;  // both turned by 90 deg about z
  EXPECT_TRUE((kinematics::adjoint(r) * v).isApprox(rv, 1e-15));
  EXPECT_TRUE((kinematics::adjoint_inverse(r) * rv).isApprox(v, 1e-15));
}

TEST(Adjoint, BodyToSpatial_MatchesFiniteDifferences) {
  Vec6 xi;
  xi << 0.1, -0.2, 0.3, 0.4, 0.5, -0.6;
  const Se3 g0{kinematics::exp_se3((Vec6{} << 0.3, 0.1, -0.2, 0.7, -0.3, 0.2).finished())};
  auto g = [&](double t) { return g0 * kinematics::exp_se3(xi * t); };
  const double h{1e-6};
  // Spatial velocity (g' g^-1)^v at t = 0 by differences of log(g(t) g(0)^-1).
  const Vec6 spatial{(kinematics::log_se3(g(h) * g0.inverse()) - kinematics::log_se3(g(-h) * g0.inverse())) / (2 * h)};
  EXPECT_TRUE(spatial.isApprox(kinematics::adjoint(g0) * xi, 1e-8));
  EXPECT_TRUE(body_velocity_fd(g, 0.0).isApprox(xi, 1e-8));
}

TEST(Law53, Composition_FingertipBodyTwistIsAdTOTimesObjectPlusRelative) {
  // g_WT = g_WO g_OT: V^b_WT = Ad(g_TO) V^b_WO + V^b_OT, and V^b_OT = Ad(g_T,Lf) V_{Lo Lf} for a
  // contact frame L_f fixed in T (the form (53) uses), checked by differences of the composition.
  Vec6 v_o;
  v_o << 0.01, 0.0, 0.02, 0.1, -0.2, 0.05;
  Vec6 v_rel_lf;
  v_rel_lf << 0.001, -0.002, 0.003, 0.3, 0.2, -0.1;
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const ContactCoordinates eta{Vec2{0.1, 0.7}, Vec2{-0.2, 0.3}, 0.4};
  const Se3 g_ot0{fingertip_pose_in_object(o, f, eta)};
  const Se3 g_t_lf{f.contact_frame(eta.alpha_f)};
  const Se3 g_wo0{kinematics::exp_se3((Vec6{} << 0.0, 0.0, 0.56, 0.0, 0.0, 0.3).finished())};
  // L_f (fixed in T) moves relative to L_o (fixed in O) with body twist v_rel_lf.
  const Se3 g_o_lo{o.contact_frame(eta.alpha_o)};
  const Se3 g_lo_lf0{g_o_lo.inverse() * g_ot0 * g_t_lf};
  auto g_wt = [&](double t) {
    const Se3 g_wo{g_wo0 * kinematics::exp_se3(v_o * t)};
    const Se3 g_lo_lf{g_lo_lf0 * kinematics::exp_se3(v_rel_lf * t)};
    return g_wo * g_o_lo * g_lo_lf * g_t_lf.inverse();
  };
  const Vec6 predicted{kinematics::adjoint_inverse(g_ot0) * v_o + kinematics::adjoint(g_t_lf) * v_rel_lf};
  EXPECT_TRUE(body_velocity_fd(g_wt, 0.0).isApprox(predicted, 1e-7)) << body_velocity_fd(g_wt, 0.0).transpose();
}

// Moves object and fingertip for one small step with the twists (53) gives and reads the contact
// coordinates back from the poses (the geometric inversion).
struct Moved {
  ContactFromPose before;
  ContactFromPose after;
};

Moved move(const ContactCoordinates& eta, const Vec6& v_o, const Vec6& v_rel_lf, double h, double gap = 0.0) {
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  Se3 g_ot{fingertip_pose_in_object(o, f, eta)};
  g_ot.translation += gap * g_ot.translation.normalized();
  const Se3 g_wo{kinematics::exp_se3((Vec6{} << 0.05, -0.02, 0.56, 0.2, 0.1, 0.3).finished())};
  const Se3 g_wt{g_wo * g_ot};
  const Vec6 v_t{kinematics::adjoint_inverse(g_ot) * v_o + kinematics::adjoint(f.contact_frame(eta.alpha_f)) * v_rel_lf};
  const Se3 g_wo1{g_wo * kinematics::exp_se3(v_o * h)};
  const Se3 g_wt1{g_wt * kinematics::exp_se3(v_t * h)};
  return {contact_from_pose(o, f, g_ot), contact_from_pose(o, f, g_wo1.inverse() * g_wt1)};
}

TEST(Law53, ObjectTwistAlone_CarriesTheFingersWithTheObject) {
  Vec6 v_o;
  v_o << 0.0, 0.0, 0.01, 0.2, -0.1, 0.3;
  const ContactCoordinates eta{Vec2{0.05, 2.6}, Vec2{0.1, -0.2}, 0.2};
  const Moved m{move(eta, v_o, Vec6::Zero(), 0.01)};
  EXPECT_TRUE(m.after.eta.alpha_o.isApprox(m.before.eta.alpha_o, 1e-12));
  EXPECT_TRUE(m.after.eta.alpha_f.isApprox(m.before.eta.alpha_f, 1e-12));
  EXPECT_NEAR(m.after.eta.psi_rad, m.before.eta.psi_rad, 1e-12);
}

TEST(Law53, RollingTerm_MovesTheContactAtThePlannedRates) {
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const ContactCoordinates eta{Vec2{0.0, -1.65}, Vec2{0.15, 0.1}, 0.25};
  const Vec2 alpha_o_dot{0.02, 0.1};
  const double psi_dot{0.05};
  Vec6 v_o;
  v_o << 0.0, 0.0, 0.01, 0.0, 0.0, 0.0;
  for (ContactKind kind : {ContactKind::point_with_friction, ContactKind::soft_finger}) {
    ContactRates implied{};
    const Vec6 v1{rolling_twist(kind, o.geometry(eta.alpha_o), f.geometry(eta.alpha_f), eta.psi_rad, alpha_o_dot,
                                psi_dot, &implied)};
    const double h{1e-5};
    const Moved fwd{move(eta, v_o, v1, h)};
    const Moved bwd{move(eta, v_o, v1, -h)};
    const Vec2 ao_dot{(fwd.after.eta.alpha_o - bwd.after.eta.alpha_o) / (2 * h)};
    const Vec2 af_dot{(fwd.after.eta.alpha_f - bwd.after.eta.alpha_f) / (2 * h)};
    const double p_dot{(fwd.after.eta.psi_rad - bwd.after.eta.psi_rad) / (2 * h)};
    EXPECT_TRUE(ao_dot.isApprox(alpha_o_dot, 1e-6)) << ao_dot.transpose();
    EXPECT_TRUE(af_dot.isApprox(implied.alpha_f_dot, 1e-6)) << af_dot.transpose();
    EXPECT_NEAR(p_dot, kind == ContactKind::point_with_friction ? psi_dot : implied.psi_dot, 1e-6);
    // Soft: along u_o = 0 with u_f != 0 the contact angle turns by itself: psi' = T_f M_f alpha_f'.
    if (kind == ContactKind::soft_finger) {
      EXPECT_NEAR(implied.psi_dot, -std::tan(0.15) / kRf * (kRf * std::cos(0.15) * implied.alpha_f_dot(1)), 1e-12);
    }
    // Rolling keeps the surfaces touching (the gap changes only to second order).
    EXPECT_NEAR(fwd.after.gap_m, 0.0, 1e-9);
  }
}

TEST(Law53, ComplianceTerm_PressesAlongTheFingerNormalAtOneMillimetrePerSecondPerNewton) {
  // C_i = 0.001 [I 0]^T and a 1 N normal force error: the tip's centre approaches the object's
  // centre at 1 mm/s (hand derivation: v = 0.001 z_f, z_f = -n).
  const ContactCoordinates eta{Vec2{0.0, 0.5}, Vec2{0.1, -0.1}, 0.0};
  Vec6 v_rel{Vec6::Zero()};
  v_rel(2) = 0.001 * 1.0;
  const double h{1e-3};
  const Moved m{move(eta, Vec6::Zero(), v_rel, h)};
  EXPECT_NEAR((m.after.gap_m - m.before.gap_m) / h, -0.001, 1e-9);
  EXPECT_TRUE(m.after.eta.alpha_o.isApprox(m.before.eta.alpha_o, 1e-9));
}

}  // namespace
}  // namespace handrig::manipulation
