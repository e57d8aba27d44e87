#pragma once
// Contact kinematics of a spherical fingertip rolling on a spherical object: the charts, the
// geometric parameters (M, K, T), Montana's equations and their inversions, in the notation of
// Murray, Li and Sastry (MLS, Ch. 5) that the paper (Liu, Xu, Li 2004, Sec. VII) follows.
// Units: metres, radians, seconds. Twists are (v, w), linear part first (handrig::kinematics).
//
// Charts (docs/manipulation.md, "Charts"). Both surfaces use the right-handed latitude-longitude
// chart s(u, v) = (cos u cos v, cos u sin v, -sin u), whose Gauss frame
//   x = s_u = (-sin u cos v, -sin u sin v, -cos u),  y = s_v / cos u = (-sin v, cos v, 0),
//   z = x X y = s (the OUTWARD normal)
// gives M = diag(rho, rho cos u), K = I / rho, T = [0, -tan(u) / rho] for a sphere of radius rho.
//   * Object (frame O at the sphere's centre): c_o(u, v) = R s(u, v). u_o = 0 is the equator of
//     O (the great circle z_O = 0), v_o the longitude about z_O from x_O, counter-clockwise;
//     u_o > 0 is SOUTH of the equator (u_o = -latitude; this sign makes the chart right-handed).
//     On the equator x_o = -z_O (down), y_o = east, z_o = outward. The paper's contacts
//     alpha_o = (0, v) lie on u_o = 0, at longitude v.
//   * Fingertip (frame T of the hand description: origin at the tip's centre, z_T the pole):
//     c_f(u, v) = r_f Q s(u, v) = r_f (sin u, cos u sin v, cos u cos v), Q = [e3 e2 -e1]. The
//     pole is alpha_f = (0, 0), with x_f = x_T, y_f = y_T, z_f = z_T there; u_f tilts the contact
//     towards +x_T, v_f towards +y_T. The chart's singular points (+-r_f, 0, 0) lie on the rim,
//     outside the tactile pad.
// Contact frames: L_o is the object's Gauss frame at alpha_o (origin at the contact point, in
// O), L_f the fingertip's at alpha_f (in T). psi is the angle from x_o to x_f, with (MLS 5.2)
//   R_{L_o L_f} = [cos psi, -sin psi, 0; -sin psi, -cos psi, 0; 0, 0, -1],
// so z_f = -z_o: z_f is the finger's outward normal, pointing INTO the object. The force x_i
// the finger exerts on the object is expressed in L_f (x_i3 > 0 presses), which is gfo's contact
// frame [t1 t2 n] with t1 = x_f (gfo::Contact::tangent).

#include "handrig/kinematics/se3.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace handrig::manipulation {

using kinematics::Mat3;
using kinematics::Mat6;
using kinematics::Se3;
using kinematics::Vec3;
using kinematics::Vec6;
using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Row2 = Eigen::RowVector2d;

/// The contact models of gfo (paper eqs. 2-3) that the rolling term V^1 is written for.
enum class ContactKind : std::uint8_t {
  point_with_friction,  ///< rolling and spinning allowed, no sliding (x_i in R^3)
  soft_finger,         ///< rolling only: no sliding, no spin about the normal (x_i in R^4)
};

/// Contact coordinates eta = (alpha_o, alpha_f, psi) [rad] (paper Sec. VII, MLS 5.2).
struct ContactCoordinates {
  Vec2 alpha_o{Vec2::Zero()};  ///< (u_o, v_o) on the object's chart [rad]
  Vec2 alpha_f{Vec2::Zero()};  ///< (u_f, v_f) on the fingertip's chart [rad]
  double psi_rad{0.0};         ///< contact angle from x_o to x_f [rad]
};

/// Rates of the contact coordinates [rad/s].
struct ContactRates {
  Vec2 alpha_o_dot{Vec2::Zero()};
  Vec2 alpha_f_dot{Vec2::Zero()};
  double psi_dot{0.0};
};

/// The geometric parameters of a surface at a point of its chart (MLS 5.2).
struct SurfaceGeometry {
  Mat2 metric_m{Mat2::Identity()};        ///< M = diag(|c_u|, |c_v|) [m/rad]
  Mat2 curvature_per_m{Mat2::Identity()}; ///< K [1/m] (positive for a convex surface)
  Row2 torsion_per_m{Row2::Zero()};       ///< T [1/m]
};

/// The chart of a sphere of radius rho, centred at its frame's origin: c(alpha) = rho Q s(alpha).
class SphereChart {
 public:
  /// The object's chart (Q = I), in O. Throws std::invalid_argument unless radius_m > 0.
  static SphereChart object(double radius_m);
  /// The fingertip's chart (Q = [e3 e2 -e1]), in T. Throws unless radius_m > 0.
  static SphereChart fingertip(double radius_m);

  [[nodiscard]] double radius_m() const noexcept { return radius_m_; }
  /// c(alpha): the surface point [m] in the chart's frame.
  [[nodiscard]] Vec3 point(const Vec2& alpha) const noexcept;
  /// The Gauss frame [x y z] at alpha (columns, in the chart's frame); z the outward normal.
  [[nodiscard]] Mat3 gauss_frame(const Vec2& alpha) const noexcept;
  /// g_{B,L}: the contact frame at alpha (origin c(alpha), axes the Gauss frame) in the chart's
  /// frame B (O or T).
  [[nodiscard]] Se3 contact_frame(const Vec2& alpha) const noexcept;
  /// The coordinates alpha of the surface point on the ray from the centre through `point`
  /// (any non-zero point in the chart's frame; its length does not matter).
  [[nodiscard]] Vec2 coordinates(const Vec3& point) const noexcept;
  /// (M, K, T) at alpha.
  [[nodiscard]] SurfaceGeometry geometry(const Vec2& alpha) const noexcept;
  /// cos u: the chart is singular where it vanishes (u = +-pi/2).
  [[nodiscard]] static double regularity(const Vec2& alpha) noexcept;

 private:
  SphereChart(double radius_m, const Mat3& q) : radius_m_{radius_m}, q_{q} {}
  double radius_m_{1.0};
  Mat3 q_{Mat3::Identity()};
};

/// R_psi = [cos psi, -sin psi; -sin psi, -cos psi] (a reflection; R_psi^2 = I).
Mat2 contact_reflection(double psi_rad) noexcept;
/// R_{L_o L_f}(psi): the rotation of L_f relative to L_o (see the header comment).
Mat3 contact_rotation(double psi_rad) noexcept;
/// R_c = [0, -1; 1, 0].
Mat2 rotation_quarter() noexcept;

/// The forward contact map: g_{O,T}(eta), the fingertip frame T in the object frame O when the
/// two surfaces touch at eta (g_{O,T} = g_{O,L_o}(alpha_o) R_{L_o L_f}(psi) g_{L_f,T}(alpha_f)).
Se3 fingertip_pose_in_object(const SphereChart& object, const SphereChart& fingertip,
                             const ContactCoordinates& eta) noexcept;

/// Montana's equations (MLS 5.2): the contact coordinates' rates for a relative twist
/// `relative_twist_lf` = V_{L_o L_f} = (v_x, v_y, v_z, w_x, w_y, w_z) [m/s, rad/s] of the finger
/// relative to the object, expressed in L_f:
///   alpha_f' = M_f^-1 (K_f + K~_o)^-1 ([-w_y; w_x] - K~_o [v_x; v_y])
///   alpha_o' = M_o^-1 R_psi (K_f + K~_o)^-1 ([-w_y; w_x] + K_f [v_x; v_y])
///   psi'     = w_z + T_f M_f alpha_f' + T_o M_o alpha_o',   K~_o = R_psi K_o R_psi;
/// v_z must be 0 for the contact to persist (not checked here).
ContactRates montana_rates(const SurfaceGeometry& object, const SurfaceGeometry& fingertip,
                           double psi_rad, const Vec6& relative_twist_lf) noexcept;

/// The rolling term V^1(eta, eta'^d) of law (53): the relative twist V_{L_o L_f} (in L_f)
/// that moves the contact point on the object at `alpha_o_dot` [rad/s] and turns the contact
/// angle at `psi_dot` [rad/s], by inverting Montana's equations under the contact model:
///   v = 0,  [w_x; w_y] = -R_c (K_f + R_psi K_o R_psi) R_psi M_o alpha_o',
///   w_z = psi' - (T_f R_psi M_o + T_o M_o) alpha_o'        (point contact with friction)
///   w_z = 0 (psi_dot is ignored: psi' follows from alpha_o')   (soft finger)
/// (the paper prints M_fi where R_psi M_oi belongs: docs/manipulation.md). `rates_out`, if not
/// null, receives the implied (alpha_o', alpha_f' = M_f^-1 R_psi M_o alpha_o', psi').
Vec6 rolling_twist(ContactKind kind, const SurfaceGeometry& object, const SurfaceGeometry& fingertip,
                   double psi_rad, const Vec2& alpha_o_dot, double psi_dot,
                   ContactRates* rates_out = nullptr) noexcept;

/// The contact coordinates recovered from the relative pose of fingertip and object.
struct ContactFromPose {
  ContactCoordinates eta{};
  /// |c| - R - r_f: distance between the surfaces along the line of centres [m] (< 0: pressed in).
  double gap_m{0.0};
  /// The angle between the fingertip's normal at alpha_f and the line of centres [rad]: 0 when
  /// alpha_f is the geometric contact point (always 0 for the geometric inversion).
  double normal_misalignment_rad{0.0};
};

/// Inversion of the contact map from the pose alone: alpha_o and alpha_f on the line of centres,
/// psi from the frames. `g_ot` is the fingertip frame T in O (its origin the tip's centre).
ContactFromPose contact_from_pose(const SphereChart& object, const SphereChart& fingertip,
                                  const Se3& g_ot) noexcept;

/// Inversion with a measured fingertip location `alpha_f` (tactile): the contact point
/// g_ot c_f(alpha_f) gives alpha_o, and psi comes from x_f(alpha_f) and the object's frame there.
ContactFromPose contact_from_pose(const SphereChart& object, const SphereChart& fingertip, const Se3& g_ot,
                                  const Vec2& alpha_f) noexcept;

}  // namespace handrig::manipulation
