// Charts against finite differences and hand-derived values; Montana's equations against an
// independent numerical simulation of a fingertip sphere rolling on an object sphere.
#include "handrig/manipulation/contact_kinematics.hpp"

#include "handrig/hand_description/hand_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace handrig::manipulation {
namespace {

constexpr double kPi{std::numbers::pi};
constexpr double kR{0.122};   // object radius [m] (the paper's experiments)
constexpr double kRf{0.02};   // fingertip radius [m]

// --- Charts --------------------------------------------------------------------------------

TEST(SphereChart, ObjectEquator_PointsAndFrameAsDocumented) {
  const SphereChart o{SphereChart::object(kR)};
  // alpha_o = (0, v): the equator z_O = 0 at longitude v, x_o down, y_o east, z_o out.
  const double v{(5.0 / 6.0 + 0.01) * kPi};
  const Vec3 p{o.point(Vec2{0.0, v})};
  EXPECT_NEAR(p.x(), kR * std::cos(v), 1e-15);
  EXPECT_NEAR(p.y(), kR * std::sin(v), 1e-15);
  EXPECT_NEAR(p.z(), 0.0, 1e-15);
  const Mat3 f{o.gauss_frame(Vec2{0.0, v})};
  EXPECT_TRUE(f.col(0).isApprox(Vec3{0, 0, -1}, 1e-15));
  EXPECT_TRUE(f.col(1).isApprox(Vec3{-std::sin(v), std::cos(v), 0}, 1e-15));
  EXPECT_TRUE(f.col(2).isApprox(p / kR, 1e-15));
  EXPECT_NEAR(f.determinant(), 1.0, 1e-15);
  // u_o > 0 is south of the equator.
  EXPECT_LT(o.point(Vec2{0.3, v}).z(), 0.0);
}

TEST(SphereChart, FingertipPole_IsAlphaZeroWithTheTipFrameAxes) {
  const SphereChart f{SphereChart::fingertip(kRf)};
  EXPECT_TRUE(f.point(Vec2::Zero()).isApprox(Vec3{0, 0, kRf}, 1e-15));
  EXPECT_TRUE(f.gauss_frame(Vec2::Zero()).isApprox(Mat3::Identity(), 1e-15));
  // u_f tilts towards +x_T, v_f towards +y_T.
  EXPECT_GT(f.point(Vec2{0.2, 0.0}).x(), 0.0);
  EXPECT_GT(f.point(Vec2{0.0, 0.2}).y(), 0.0);
  EXPECT_NEAR(f.gauss_frame(Vec2{0.3, -0.4}).determinant(), 1.0, 1e-14);
}

// M, K, T from their definitions (MLS 5.2) by central differences of c(alpha) and its frame:
// c_u = x M_11, c_v = y M_22, K = [x y]^T [z_u / M_11, z_v / M_22], T = y^T [x_u / M_11, x_v / M_22].
void expect_geometry_matches_differences(const SphereChart& chart, const Vec2& alpha) {
  const double h{1e-6};
  const Vec2 du{h, 0.0};
  const Vec2 dv{0.0, h};
  const Vec3 c_u{(chart.point(alpha + du) - chart.point(alpha - du)) / (2 * h)};
  const Vec3 c_v{(chart.point(alpha + dv) - chart.point(alpha - dv)) / (2 * h)};
  const Mat3 fr{chart.gauss_frame(alpha)};
  const SurfaceGeometry g{chart.geometry(alpha)};
  EXPECT_TRUE(c_u.isApprox(fr.col(0) * g.metric_m(0, 0), 1e-8));
  EXPECT_TRUE(c_v.isApprox(fr.col(1) * g.metric_m(1, 1), 1e-8));
  EXPECT_NEAR(g.metric_m(0, 1), 0.0, 0.0);
  const Mat3 f_u{(chart.gauss_frame(alpha + du) - chart.gauss_frame(alpha - du)) / (2 * h)};
  const Mat3 f_v{(chart.gauss_frame(alpha + dv) - chart.gauss_frame(alpha - dv)) / (2 * h)};
  Mat2 k;
  k << fr.col(0).dot(f_u.col(2)) / g.metric_m(0, 0), fr.col(0).dot(f_v.col(2)) / g.metric_m(1, 1),
      fr.col(1).dot(f_u.col(2)) / g.metric_m(0, 0), fr.col(1).dot(f_v.col(2)) / g.metric_m(1, 1);
  EXPECT_TRUE(k.isApprox(g.curvature_per_m, 1e-7)) << k;
  const Row2 t{fr.col(1).dot(f_u.col(0)) / g.metric_m(0, 0), fr.col(1).dot(f_v.col(0)) / g.metric_m(1, 1)};
  EXPECT_NEAR(t(0), g.torsion_per_m(0), 1e-6);
  EXPECT_NEAR(t(1), g.torsion_per_m(1), 1e-6);
  // The inverse chart returns alpha.
  EXPECT_TRUE(chart.coordinates(chart.point(alpha)).isApprox(alpha, 1e-12));
}

TEST(SphereChart, ObjectGeometry_MatchesFiniteDifferences) {
  const SphereChart o{SphereChart::object(kR)};
  for (const Vec2& a : {Vec2{0.0, 2.7}, Vec2{0.4, -1.2}, Vec2{-0.7, 0.3}}) expect_geometry_matches_differences(o, a);
  // Closed form for the sphere: M = diag(R, R cos u), K = I/R, T = [0, -tan u / R].
  const SurfaceGeometry g{o.geometry(Vec2{0.4, 1.0})};
  EXPECT_NEAR(g.metric_m(1, 1), kR * std::cos(0.4), 1e-15);
  EXPECT_NEAR(g.torsion_per_m(1), -std::tan(0.4) / kR, 1e-12);
}

TEST(SphereChart, FingertipGeometry_MatchesFiniteDifferences) {
  const SphereChart f{SphereChart::fingertip(kRf)};
  for (const Vec2& a : {Vec2{0.0, 0.0}, Vec2{0.3, -0.5}, Vec2{-0.6, 0.2}}) expect_geometry_matches_differences(f, a);
}

TEST(SphereChart, NonPositiveRadius_ThrowsNamingTheChart) {
  try {
    (void)SphereChart::object(0.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string{e.what()}.find("object"), std::string::npos);
  }
}

TEST(ContactMap, ForwardThenInverse_RecoversEta) {
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const ContactCoordinates eta{Vec2{0.2, -1.3}, Vec2{-0.3, 0.4}, 0.7};
  const Se3 g_ot{fingertip_pose_in_object(o, f, eta)};
  // The tip's centre lies on the outward normal at distance R + r_f.
  EXPECT_TRUE(g_ot.translation.isApprox((kR + kRf) * o.gauss_frame(eta.alpha_o).col(2), 1e-12));
  for (const ContactFromPose& r : {contact_from_pose(o, f, g_ot), contact_from_pose(o, f, g_ot, eta.alpha_f)}) {
    EXPECT_TRUE(r.eta.alpha_o.isApprox(eta.alpha_o, 1e-12));
    EXPECT_TRUE(r.eta.alpha_f.isApprox(eta.alpha_f, 1e-12));
    EXPECT_NEAR(r.eta.psi_rad, eta.psi_rad, 1e-12);
    EXPECT_NEAR(r.gap_m, 0.0, 1e-14);
    EXPECT_NEAR(r.normal_misalignment_rad, 0.0, 1e-6);
  }
}

TEST(ContactMap, HomeGraspOnTheEquator_HasPsiZeroAtThePole) {
  // hand_description's fingertip_pose_for_contact: z_T = -n, x_T = -z_W; on the equator this is
  // x_f = x_o (both down), so psi = 0 and alpha_f = 0 (docs/manipulation.md).
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const double v{0.4};
  const Vec3 n{std::cos(v), std::sin(v), 0.0};
  Se3 g_ot{};
  g_ot.rotation.col(0) = Vec3{0, 0, -1};
  g_ot.rotation.col(2) = -n;
  g_ot.rotation.col(1) = g_ot.rotation.col(2).cross(g_ot.rotation.col(0));
  g_ot.translation = (kR + kRf - 0.0005) * n;
  const ContactFromPose r{contact_from_pose(o, f, g_ot)};
  EXPECT_NEAR(r.eta.alpha_o(0), 0.0, 1e-15);
  EXPECT_NEAR(r.eta.alpha_o(1), v, 1e-15);
  EXPECT_NEAR(r.eta.alpha_f.norm(), 0.0, 1e-15);
  EXPECT_NEAR(r.eta.psi_rad, 0.0, 1e-15);
  EXPECT_NEAR(r.gap_m, -0.0005, 1e-15);
}

TEST(ContactAlgebra, ReflectionAndQuarterTurn_AnticommuteAsThePaperUses) {
  const Mat2 r{contact_reflection(0.3)};
  EXPECT_TRUE((r * r).isApprox(Mat2::Identity(), 1e-15));
  EXPECT_TRUE((r * rotation_quarter()).isApprox(-rotation_quarter() * r, 1e-15));
}

// --- An independent simulation of pure rolling ----------------------------------------------
// State: the fingertip's orientation R (T in O) and centre c (in O). The fingertip turns at w(t)
// (in O); pure rolling keeps the fingertip's material point at the contact p = R_o c/|c| still
// on the object: c' = w x (c - p). Integrated by classical RK4 on (R, c) with small steps. The
// contact coordinates are read off the geometry with the test's own formulas (below), never
// with the library's inversion.

struct RollState {
  Mat3 rot{Mat3::Identity()};
  Vec3 centre{Vec3::Zero()};
};

struct RollDeriv {
  Mat3 rot_dot{Mat3::Zero()};
  Vec3 centre_dot{Vec3::Zero()};
};

Mat3 hat3(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

template <class Omega>
RollDeriv roll_rhs(const RollState& s, const Omega& omega, double t) {
  const Vec3 w{omega(s, t)};
  const Vec3 p{kR * s.centre / s.centre.norm()};
  return {hat3(w) * s.rot, w.cross(s.centre - p)};
}

template <class Omega>
RollState roll_step(const RollState& s, const Omega& omega, double t, double h) {
  auto add = [](const RollState& a, const RollDeriv& d, double k) {
    return RollState{a.rot + k * d.rot_dot, a.centre + k * d.centre_dot};
  };
  const RollDeriv k1{roll_rhs(s, omega, t)};
  const RollDeriv k2{roll_rhs(add(s, k1, h / 2), omega, t + h / 2)};
  const RollDeriv k3{roll_rhs(add(s, k2, h / 2), omega, t + h / 2)};
  const RollDeriv k4{roll_rhs(add(s, k3, h), omega, t + h)};
  RollState n{s.rot + h / 6 * (k1.rot_dot + 2 * k2.rot_dot + 2 * k3.rot_dot + k4.rot_dot),
              s.centre + h / 6 * (k1.centre_dot + 2 * k2.centre_dot + 2 * k3.centre_dot + k4.centre_dot)};
  // Re-orthonormalise (RK4 leaves R off SO(3) by O(h^5)).
  const Eigen::JacobiSVD<Mat3> svd{n.rot, Eigen::ComputeFullU | Eigen::ComputeFullV};
  n.rot = svd.matrixU() * svd.matrixV().transpose();
  return n;
}

// The test's own reading of the geometry: object chart c = R (cu cv, cu sv, -su); fingertip
// chart c = r (su, cu sv, cu cv); psi = atan2(-x_f . y_o, x_f . x_o).
ContactCoordinates read_contact(const RollState& s) {
  const Vec3 n{s.centre.normalized()};  // object's outward normal at the contact, in O
  ContactCoordinates eta{};
  eta.alpha_o = Vec2{std::asin(-n.z()), std::atan2(n.y(), n.x())};
  const Vec3 d{s.rot.transpose() * (-n)};  // from the tip's centre to the contact, in T
  eta.alpha_f = Vec2{std::asin(d.x()), std::atan2(d.y(), d.z())};
  const double uo{eta.alpha_o(0)}, vo{eta.alpha_o(1)}, uf{eta.alpha_f(0)}, vf{eta.alpha_f(1)};
  const Vec3 x_o{-std::sin(uo) * std::cos(vo), -std::sin(uo) * std::sin(vo), -std::cos(uo)};
  const Vec3 y_o{-std::sin(vo), std::cos(vo), 0.0};
  const Vec3 x_f_t{std::cos(uf), -std::sin(uf) * std::sin(vf), -std::sin(uf) * std::cos(vf)};
  const Vec3 x_f{s.rot * x_f_t};
  eta.psi_rad = std::atan2(-x_f.dot(y_o), x_f.dot(x_o));
  return eta;
}

// The rolling motion's relative twist V_{L_o L_f} in L_f: no velocity of the fingertip's
// material point at the contact, angular velocity w (in O) rotated into L_f's axes.
Vec6 relative_twist_lf(const RollState& s, const Vec3& w_o) {
  const ContactCoordinates eta{read_contact(s)};
  const double uf{eta.alpha_f(0)}, vf{eta.alpha_f(1)};
  Mat3 lf_in_t;
  lf_in_t.col(0) = Vec3{std::cos(uf), -std::sin(uf) * std::sin(vf), -std::sin(uf) * std::cos(vf)};
  lf_in_t.col(1) = Vec3{0.0, std::cos(vf), -std::sin(vf)};
  lf_in_t.col(2) = lf_in_t.col(0).cross(lf_in_t.col(1));
  Vec6 v{Vec6::Zero()};
  v.tail<3>() = (s.rot * lf_in_t).transpose() * w_o;
  return v;
}

RollState start_state(const ContactCoordinates& eta) {
  // The start pose written out directly: centre on the object's outward normal, and the tip
  // turned so that its contact normal is -n and x_f makes the angle psi with x_o.
  const double uo{eta.alpha_o(0)}, vo{eta.alpha_o(1)}, uf{eta.alpha_f(0)}, vf{eta.alpha_f(1)};
  const Vec3 n{std::cos(uo) * std::cos(vo), std::cos(uo) * std::sin(vo), -std::sin(uo)};
  const Vec3 x_o{-std::sin(uo) * std::cos(vo), -std::sin(uo) * std::sin(vo), -std::cos(uo)};
  const Vec3 y_o{n.cross(x_o)};
  const double c{std::cos(eta.psi_rad)}, s{std::sin(eta.psi_rad)};
  Mat3 lf_in_o;
  lf_in_o.col(0) = c * x_o - s * y_o;
  lf_in_o.col(1) = -s * x_o - c * y_o;
  lf_in_o.col(2) = -n;
  Mat3 lf_in_t;
  lf_in_t.col(0) = Vec3{std::cos(uf), -std::sin(uf) * std::sin(vf), -std::sin(uf) * std::cos(vf)};
  lf_in_t.col(1) = Vec3{0.0, std::cos(vf), -std::sin(vf)};
  lf_in_t.col(2) = lf_in_t.col(0).cross(lf_in_t.col(1));
  return RollState{lf_in_o * lf_in_t.transpose(), (kR + kRf) * n};
}

ContactRates finite_difference(const ContactCoordinates& a, const ContactCoordinates& b, double dt) {
  return {(b.alpha_o - a.alpha_o) / dt, (b.alpha_f - a.alpha_f) / dt, (b.psi_rad - a.psi_rad) / dt};
}

TEST(Montana, SphereRollingOnSphere_RatesMatchTheSimulatedContactMotion) {
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const ContactCoordinates eta0{Vec2{0.25, 0.8}, Vec2{-0.3, 0.35}, 0.6};
  RollState s{start_state(eta0)};
  ASSERT_TRUE(read_contact(s).alpha_o.isApprox(eta0.alpha_o, 1e-12));
  ASSERT_NEAR(read_contact(s).psi_rad, eta0.psi_rad, 1e-12);
  // A time-varying spin, with a component about the normal (allowed for pcwf).
  auto omega = [](const RollState&, double t) {
    return Vec3{0.8 + 0.3 * std::sin(3 * t), -0.5 + 0.2 * t, 0.4 * std::cos(2 * t)};
  };
  const double h{1e-4};
  double t{0.0};
  for (int check{0}; check < 5; ++check) {
    for (int k{0}; k < 1000; ++k, t += h) s = roll_step(s, omega, t, h);
    // Central difference of the simulated coordinates over +-h.
    const RollState ahead{roll_step(s, omega, t, h)};
    RollState behind{s};
    behind = roll_step(s, omega, t, -h);
    const ContactRates fd{finite_difference(read_contact(behind), read_contact(ahead), 2 * h)};
    const ContactCoordinates eta{read_contact(s)};
    const ContactRates m{montana_rates(o.geometry(eta.alpha_o), f.geometry(eta.alpha_f), eta.psi_rad,
                                       relative_twist_lf(s, omega(s, t)))};
    EXPECT_TRUE(m.alpha_o_dot.isApprox(fd.alpha_o_dot, 1e-6)) << m.alpha_o_dot.transpose() << " vs " << fd.alpha_o_dot.transpose();
    EXPECT_TRUE(m.alpha_f_dot.isApprox(fd.alpha_f_dot, 1e-6)) << m.alpha_f_dot.transpose() << " vs " << fd.alpha_f_dot.transpose();
    EXPECT_NEAR(m.psi_dot, fd.psi_dot, 1e-6 * (1.0 + std::abs(fd.psi_dot)));
    // The contact persists: the surfaces stay touching.
    EXPECT_NEAR(s.centre.norm(), kR + kRf, 1e-12);
  }
}

TEST(Montana, SphereRollingOnSphere_IntegratedCoordinatesFollowTheSimulation) {
  // Integrate Montana's ODE (RK4, same steps) beside the simulation for 1 s.
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const ContactCoordinates eta0{Vec2{-0.2, 2.2}, Vec2{0.25, -0.3}, -0.4};
  RollState s{start_state(eta0)};
  auto omega = [](const RollState&, double t) { return Vec3{-0.6, 0.9 * std::cos(t), 0.3 + 0.5 * t}; };
  auto rates = [&](const ContactCoordinates& e, const RollState& st, double t) {
    // The relative twist in L_f from the state of the integrated coordinates: rotate w (in O)
    // into L_f(eta) by the forward contact map (R_{O L_f} = R_{O L_o} R_{L_o L_f}).
    const Mat3 lf_in_o{o.gauss_frame(e.alpha_o) * contact_rotation(e.psi_rad)};
    Vec6 v{Vec6::Zero()};
    v.tail<3>() = lf_in_o.transpose() * omega(st, t);
    return montana_rates(o.geometry(e.alpha_o), f.geometry(e.alpha_f), e.psi_rad, v);
  };
  auto add = [](const ContactCoordinates& e, const ContactRates& r, double k) {
    return ContactCoordinates{e.alpha_o + k * r.alpha_o_dot, e.alpha_f + k * r.alpha_f_dot, e.psi_rad + k * r.psi_dot};
  };
  ContactCoordinates e{eta0};
  const double h{1e-3};
  double t{0.0};
  for (int k{0}; k < 1000; ++k, t += h) {
    const ContactRates k1{rates(e, s, t)};
    const ContactRates k2{rates(add(e, k1, h / 2), s, t + h / 2)};
    const ContactRates k3{rates(add(e, k2, h / 2), s, t + h / 2)};
    const ContactRates k4{rates(add(e, k3, h), s, t + h)};
    e.alpha_o += h / 6 * (k1.alpha_o_dot + 2 * k2.alpha_o_dot + 2 * k3.alpha_o_dot + k4.alpha_o_dot);
    e.alpha_f += h / 6 * (k1.alpha_f_dot + 2 * k2.alpha_f_dot + 2 * k3.alpha_f_dot + k4.alpha_f_dot);
    e.psi_rad += h / 6 * (k1.psi_dot + 2 * k2.psi_dot + 2 * k3.psi_dot + k4.psi_dot);
    s = roll_step(s, omega, t, h);
  }
  const ContactCoordinates sim{read_contact(s)};
  EXPECT_GT((sim.alpha_o - eta0.alpha_o).norm(), 0.03);  // it did move (the tip moves R/r_f times more)
  EXPECT_GT((sim.alpha_f - eta0.alpha_f).norm(), 0.2);
  EXPECT_TRUE(e.alpha_o.isApprox(sim.alpha_o, 1e-8)) << e.alpha_o.transpose() << " vs " << sim.alpha_o.transpose();
  EXPECT_TRUE(e.alpha_f.isApprox(sim.alpha_f, 1e-8)) << e.alpha_f.transpose() << " vs " << sim.alpha_f.transpose();
  EXPECT_NEAR(e.psi_rad, sim.psi_rad, 1e-8);
}

TEST(RollingTwist, PointWithFriction_DrivesTheSimulatedContactAtThePlannedRates) {
  // V^1 from the planned alpha_o' and psi', turned into the simulation's angular velocity: the
  // simulated contact must move at exactly those rates.
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const ContactCoordinates eta0{Vec2{0.1, -1.6}, Vec2{0.2, -0.1}, 0.3};
  const Vec2 alpha_o_dot{0.05, 0.12};
  const double psi_dot{-0.2};
  auto omega = [&](const RollState& st, double) {
    const ContactCoordinates e{read_contact(st)};
    const Vec6 v1{rolling_twist(ContactKind::point_with_friction, o.geometry(e.alpha_o), f.geometry(e.alpha_f),
                                e.psi_rad, alpha_o_dot, psi_dot)};
    EXPECT_NEAR(v1.head<3>().norm(), 0.0, 0.0);
    const Mat3 lf_in_o{o.gauss_frame(e.alpha_o) * contact_rotation(e.psi_rad)};
    return Vec3{lf_in_o * v1.tail<3>()};
  };
  RollState s{start_state(eta0)};
  const double h{1e-4};
  double t{0.0};
  for (int k{0}; k < 5000; ++k, t += h) s = roll_step(s, omega, t, h);
  const ContactCoordinates e{read_contact(s)};
  EXPECT_TRUE(e.alpha_o.isApprox(eta0.alpha_o + 0.5 * alpha_o_dot, 1e-9)) << e.alpha_o.transpose();
  EXPECT_NEAR(e.psi_rad, eta0.psi_rad + 0.5 * psi_dot, 1e-9);
}

TEST(RollingTwist, SoftFinger_NoSpinAndItsRatesAreMontanas) {
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const ContactCoordinates e{Vec2{0.3, 0.5}, Vec2{-0.25, 0.4}, 1.1};
  ContactRates implied{};
  const Vec6 v1{rolling_twist(ContactKind::soft_finger, o.geometry(e.alpha_o), f.geometry(e.alpha_f), e.psi_rad,
                              Vec2{0.07, -0.02}, 5.0, &implied)};
  EXPECT_EQ(v1(5), 0.0);
  EXPECT_EQ(v1.head<3>().norm(), 0.0);
  const ContactRates m{montana_rates(o.geometry(e.alpha_o), f.geometry(e.alpha_f), e.psi_rad, v1)};
  EXPECT_TRUE(m.alpha_o_dot.isApprox(Vec2{0.07, -0.02}, 1e-12));
  EXPECT_TRUE(m.alpha_f_dot.isApprox(implied.alpha_f_dot, 1e-12));
  EXPECT_NEAR(m.psi_dot, implied.psi_dot, 1e-12);
}

TEST(RollingTwist, PaperPrintedRows_WithMfActingOnAlphaODot_MissThePlan) {
  // The paper prints -R_c (K_f + R_psi K_o R_psi) M_f alpha_o'. For the sphere (M_o = R, M_f = r_f
  // on the equator) that turns the finger R/r_f times too little or too much: Montana's forward
  // equations then give a different alpha_o'. Our rows give back the plan.
  const SphereChart o{SphereChart::object(kR)};
  const SphereChart f{SphereChart::fingertip(kRf)};
  const SurfaceGeometry go{o.geometry(Vec2::Zero())};
  const SurfaceGeometry gf{f.geometry(Vec2::Zero())};
  const Vec2 plan{0.0, 0.1};
  const Mat2 rp{contact_reflection(0.0)};
  Vec6 printed{Vec6::Zero()};
  printed.segment<2>(3) = -rotation_quarter() * (gf.curvature_per_m + rp * go.curvature_per_m * rp) * gf.metric_m * plan;
  const ContactRates from_printed{montana_rates(go, gf, 0.0, printed)};
  // Hand derivation: w_x = (1 + r_f/R) 0.1, so alpha_o' = -0.1 r_f / R (the missing R_psi flips it).
  EXPECT_NEAR(from_printed.alpha_o_dot(1), -plan(1) * kRf / kR, 1e-12);
  const ContactRates from_ours{montana_rates(go, gf, 0.0, rolling_twist(ContactKind::point_with_friction, go, gf, 0.0, plan, 0.0))};
  EXPECT_NEAR(from_ours.alpha_o_dot(1), plan(1), 1e-12);
}

}  // namespace
}  // namespace handrig::manipulation

namespace handrig::manipulation {
namespace {

// The plant places a contact through hand_description::object_chart_site; the controller reads the same
// contact through the object's chart. Both must name the same point, also off the equator
// (before, the bus's emulator took u_o for the latitude and mirrored such a grasp).
TEST(ObjectChartSite, NamesTheChartsPoint_OffTheEquatorToo) {
  const SphereChart object{SphereChart::object(0.122)};
  for (const Vec2& alpha : {Vec2{0.0, 0.0}, Vec2{0.3, 2.6}, Vec2{-0.4, -1.6}, Vec2{1.2, 0.5}}) {
    const hand_description::ContactSite site{hand_description::object_chart_site(alpha(0), alpha(1))};
    EXPECT_TRUE((0.122 * hand_description::outward_normal(site)).isApprox(object.point(alpha), 1e-14)) << alpha.transpose();
  }
  // By hand: u_o = +30 deg lies south, at z = -R sin 30 deg = -R / 2.
  const hand_description::ContactSite south{hand_description::object_chart_site(std::numbers::pi / 6.0, 0.0)};
  EXPECT_NEAR(hand_description::outward_normal(south).z(), -0.5, 1e-15);
  EXPECT_NEAR(south.latitude_rad, -std::numbers::pi / 6.0, 1e-15);
}

}  // namespace
}  // namespace handrig::manipulation
