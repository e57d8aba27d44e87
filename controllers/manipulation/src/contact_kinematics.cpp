#include "handrig/manipulation/contact_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace handrig::manipulation {
namespace {

// s(u, v) and its Gauss frame, before the chart's rotation Q.
Mat3 unit_gauss_frame(const Vec2& alpha) noexcept {
  const double su{std::sin(alpha(0))};
  const double cu{std::cos(alpha(0))};
  const double sv{std::sin(alpha(1))};
  const double cv{std::cos(alpha(1))};
  Mat3 f;
  f.col(0) = Vec3{-su * cv, -su * sv, -cu};
  f.col(1) = Vec3{-sv, cv, 0.0};
  f.col(2) = Vec3{cu * cv, cu * sv, -su};
  return f;
}

}  // namespace

SphereChart SphereChart::object(double radius_m) {
  if (!(radius_m > 0.0)) throw std::invalid_argument{"SphereChart::object: radius_m must be > 0"};
  return SphereChart{radius_m, Mat3::Identity()};
}

SphereChart SphereChart::fingertip(double radius_m) {
  if (!(radius_m > 0.0)) throw std::invalid_argument{"SphereChart::fingertip: radius_m must be > 0"};
  Mat3 q;
  q << 0.0, 0.0, -1.0,  //
      0.0, 1.0, 0.0,    //
      1.0, 0.0, 0.0;
  return SphereChart{radius_m, q};
}

Vec3 SphereChart::point(const Vec2& alpha) const noexcept {
  return radius_m_ * (q_ * unit_gauss_frame(alpha).col(2));
}

Mat3 SphereChart::gauss_frame(const Vec2& alpha) const noexcept { return q_ * unit_gauss_frame(alpha); }

Se3 SphereChart::contact_frame(const Vec2& alpha) const noexcept {
  Se3 g{};
  g.rotation = gauss_frame(alpha);
  g.translation = radius_m_ * g.rotation.col(2);
  return g;
}

Vec2 SphereChart::coordinates(const Vec3& point_in_frame) const noexcept {
  const Vec3 s{q_.transpose() * point_in_frame};
  return Vec2{std::atan2(-s.z(), std::hypot(s.x(), s.y())), std::atan2(s.y(), s.x())};
}

SurfaceGeometry SphereChart::geometry(const Vec2& alpha) const noexcept {
  SurfaceGeometry g{};
  const double cu{std::cos(alpha(0))};
  g.metric_m << radius_m_, 0.0, 0.0, radius_m_ * cu;
  g.curvature_per_m = Mat2::Identity() / radius_m_;
  g.torsion_per_m << 0.0, -std::tan(alpha(0)) / radius_m_;
  return g;
}

double SphereChart::regularity(const Vec2& alpha) noexcept { return std::cos(alpha(0)); }

Mat2 contact_reflection(double psi_rad) noexcept {
  const double c{std::cos(psi_rad)};
  const double s{std::sin(psi_rad)};
  Mat2 r;
  r << c, -s, -s, -c;
  return r;
}

Mat3 contact_rotation(double psi_rad) noexcept {
  Mat3 r{Mat3::Zero()};
  r.topLeftCorner<2, 2>() = contact_reflection(psi_rad);
  r(2, 2) = -1.0;
  return r;
}

Mat2 rotation_quarter() noexcept {
  Mat2 r;
  r << 0.0, -1.0, 1.0, 0.0;
  return r;
}

Se3 fingertip_pose_in_object(const SphereChart& object, const SphereChart& fingertip,
                             const ContactCoordinates& eta) noexcept {
  Se3 lo_lf{};
  lo_lf.rotation = contact_rotation(eta.psi_rad);
  return object.contact_frame(eta.alpha_o) * lo_lf * fingertip.contact_frame(eta.alpha_f).inverse();
}

ContactRates montana_rates(const SurfaceGeometry& object, const SurfaceGeometry& fingertip,
                           double psi_rad, const Vec6& relative_twist_lf) noexcept {
  const Mat2 r_psi{contact_reflection(psi_rad)};
  const Mat2 k_o_tilde{r_psi * object.curvature_per_m * r_psi};
  const Mat2 a_inv{(fingertip.curvature_per_m + k_o_tilde).inverse()};
  const Vec2 w_prime{-relative_twist_lf(4), relative_twist_lf(3)};
  const Vec2 v_xy{relative_twist_lf.head<2>()};
  ContactRates rates{};
  rates.alpha_f_dot = fingertip.metric_m.inverse() * (a_inv * (w_prime - k_o_tilde * v_xy));
  rates.alpha_o_dot = object.metric_m.inverse() * (r_psi * (a_inv * (w_prime + fingertip.curvature_per_m * v_xy)));
  rates.psi_dot = relative_twist_lf(5) + fingertip.torsion_per_m.dot(fingertip.metric_m * rates.alpha_f_dot) +
                  object.torsion_per_m.dot(object.metric_m * rates.alpha_o_dot);
  return rates;
}

Vec6 rolling_twist(ContactKind kind, const SurfaceGeometry& object, const SurfaceGeometry& fingertip,
                   double psi_rad, const Vec2& alpha_o_dot, double psi_dot, ContactRates* rates_out) noexcept {
  const Mat2 r_psi{contact_reflection(psi_rad)};
  // Rolling: the contact point moves at the same speed on both surfaces, M_f a_f' = R_psi M_o a_o'.
  const Vec2 finger_speed{r_psi * (object.metric_m * alpha_o_dot)};
  const Vec2 w_prime{(fingertip.curvature_per_m + r_psi * object.curvature_per_m * r_psi) * finger_speed};
  const double twist_free_psi_dot{fingertip.torsion_per_m.dot(finger_speed) +
                                  object.torsion_per_m.dot(object.metric_m * alpha_o_dot)};
  Vec6 v{Vec6::Zero()};
  v(3) = w_prime(1);   // w_x
  v(4) = -w_prime(0);  // w_y
  const double implied_psi_dot{kind == ContactKind::point_with_friction ? psi_dot : twist_free_psi_dot};
  v(5) = implied_psi_dot - twist_free_psi_dot;
  if (rates_out != nullptr) {
    rates_out->alpha_o_dot = alpha_o_dot;
    rates_out->alpha_f_dot = fingertip.metric_m.inverse() * finger_speed;
    rates_out->psi_dot = implied_psi_dot;
  }
  return v;
}

namespace {

double contact_angle(const Mat3& object_frame, const Vec3& x_f_in_o) noexcept {
  return std::atan2(-x_f_in_o.dot(object_frame.col(1)), x_f_in_o.dot(object_frame.col(0)));
}

}  // namespace

ContactFromPose contact_from_pose(const SphereChart& object, const SphereChart& fingertip,
                                  const Se3& g_ot) noexcept {
  const Vec3& c{g_ot.translation};
  const double distance{c.norm()};
  ContactFromPose out{};
  out.eta.alpha_o = object.coordinates(c);
  out.eta.alpha_f = fingertip.coordinates(g_ot.rotation.transpose() * (-c));
  const Vec3 x_f{g_ot.rotation * fingertip.gauss_frame(out.eta.alpha_f).col(0)};
  out.eta.psi_rad = contact_angle(object.gauss_frame(out.eta.alpha_o), x_f);
  out.gap_m = distance - object.radius_m() - fingertip.radius_m();
  out.normal_misalignment_rad = 0.0;
  return out;
}

ContactFromPose contact_from_pose(const SphereChart& object, const SphereChart& fingertip, const Se3& g_ot,
                                  const Vec2& alpha_f) noexcept {
  const Vec3& c{g_ot.translation};
  const double distance{c.norm()};
  const Mat3 finger_frame_o{g_ot.rotation * fingertip.gauss_frame(alpha_f)};
  ContactFromPose out{};
  out.eta.alpha_f = alpha_f;
  out.eta.alpha_o = object.coordinates(g_ot.apply(fingertip.point(alpha_f)));
  out.eta.psi_rad = contact_angle(object.gauss_frame(out.eta.alpha_o), finger_frame_o.col(0));
  out.gap_m = distance - object.radius_m() - fingertip.radius_m();
  const double cos_mis{distance > 0.0 ? std::clamp(finger_frame_o.col(2).dot(-c) / distance, -1.0, 1.0) : 1.0};
  out.normal_misalignment_rad = std::acos(cos_mis);
  return out;
}

}  // namespace handrig::manipulation
