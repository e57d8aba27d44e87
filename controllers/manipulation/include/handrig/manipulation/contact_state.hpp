#pragma once
// The measured contact state of one finger: where the contact is on the fingertip (from the
// tactile image) and the force the finger exerts on the object (from the F/T sensor), both in the
// frames of contact_kinematics.hpp. Pure functions of the readings; nothing allocates after
// construction.

#include "handrig/hand_description/tactile_layout.hpp"
#include "handrig/manipulation/contact_kinematics.hpp"

#include <cstdint>

namespace handrig::manipulation {

using Vec4 = Eigen::Vector4d;

struct TactileEstimatorConfig {
  /// Pressure of one code step [Pa] (the array's calibration: full scale / max code; the
  /// plant's default is 4e5 Pa / 4095). Used only for the force estimate.
  double pascal_per_count{4.0e5 / 4095.0};
  /// Codes at or below this are treated as 0 (rejects noise and low stuck codes).
  double threshold_counts{2.0};
  /// Only taxels within this angle [rad] of the strongest taxel enter the centroid (rejects
  /// stuck taxels elsewhere on the pad). 0.45 rad is 9 mm of arc on a 20 mm tip.
  double window_rad{0.45};
  /// Fewer active taxels than this in the window: no contact.
  int min_taxels{1};
  /// Refine the centroid by a least-squares fit of p^2 = c0 + c1 x + c2 y + c3 (x^2 + y^2) over the
  /// active taxels (x, y: azimuthal-equidistant coordinates about the centroid): exact for a
  /// Hertzian (elliptical) footprint, whose p^2 is a paraboloid in the arc distance. Needs at least
  /// 6 active taxels and a concave fit (c3 < 0); otherwise the centroid stands. Off by default:
  /// it assumes the footprint's shape, and on a footprint of another shape cut by the pad's edge
  /// it does worse than the centroid (docs/manipulation.md).
  bool paraboloid_refinement{false};
};

struct TactileEstimate {
  bool in_contact{false};
  Vec3 point_t_m{Vec3::Zero()};  ///< contact point on the dome, in T [m]
  Vec2 alpha_f{Vec2::Zero()};    ///< its fingertip chart coordinates (u_f, v_f) [rad]
  double force_n{0.0};           ///< sum of pressure x taxel area over the window [N]
  int active_taxels{0};
  bool at_edge{false};           ///< the strongest taxel is on the grid's border (less accurate)
  bool refined{false};           ///< the paraboloid fit was used
};

/// The contact location on the fingertip from a tactile image: the force-weighted centroid of the
/// taxel centres (pressure x skin area) in a window around the strongest taxel, projected radially
/// onto the dome. Accuracy (against the plant's Hertz footprint): docs/manipulation.md.
class TactileEstimator {
 public:
  /// Throws std::invalid_argument on a non-positive calibration or window, or a negative threshold.
  TactileEstimator(const hand_description::TactileLayout& layout, const TactileEstimatorConfig& config);
  [[nodiscard]] TactileEstimate estimate(const hand_description::TactileImage& image) const noexcept;
  [[nodiscard]] const hand_description::TactileLayout& layout() const noexcept { return layout_; }

 private:
  hand_description::TactileLayout layout_{};
  TactileEstimatorConfig config_{};
  SphereChart chart_;
  double cos_window_{0.0};
};

/// x_i: the force (and, for a soft finger, the moment about the normal) the finger exerts on the
/// object, in the fingertip's contact frame L_f [N, N, N, N m], from an F/T reading.
///   `wrench_s`: (f, tau) [N, N m] the fingertip exerts on the sensor, in the sensor frame S, tau
///               about S's origin (plant_models/plant_sensors' convention); with a massless tip this is
///               the wrench of the object's force on the tip, so the finger's force on the object
///               is its negative.
///   `g_ts`:     the sensor frame S in the fingertip frame T (hand description: tip_to_sensor).
///   `g_t_lf`:   the contact frame L_f in T (SphereChart::contact_frame(alpha_f)).
/// Components: (x along x_f, along y_f, along z_f = pressing, moment about z_f). The torque about
/// the contact point is tau - p x f; its normal part is x_4.
Vec4 contact_force_from_wrench(const Vec6& wrench_s, const Se3& g_ts, const Se3& g_t_lf) noexcept;

/// The contact location implied by an F/T reading alone (intrinsic tactile sensing, for a point
/// contact): the point where the wrench's line of action enters the fingertip sphere (radius
/// `fingertip_radius_m`, centred at T's origin) from outside; false if the force is below
/// `min_force_n` or the line misses the sphere. `point_t_m` in T [m].
bool contact_point_from_wrench(const Vec6& wrench_s, const Se3& g_ts, double fingertip_radius_m, double min_force_n,
                               Vec3& point_t_m) noexcept;

}  // namespace handrig::manipulation
