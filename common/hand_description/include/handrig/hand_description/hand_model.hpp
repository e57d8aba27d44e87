#pragma once
// The geometry of the three-fingered hand (HKUST hand-like: each finger a Motoman K-3S-like 6R
// arm carrying a force/torque sensor and a hemispherical tactile fingertip), and the placement of
// the fingertips on a sphere. Pure kinematics: Eigen and handrig::kinematics only. Shared by the
// plant models (which simulate this hand) and the controller (which drives it), as a robot
// description is shared by a simulator and a controller.
//
// World frame W: z up, origin on the floor at the hand's centre. Finger i's base frame B_i sits on
// the floor at radius `base_radius_m`, angle phi_i about W's z, with its x axis pointing at W's
// z axis (inward) and its z axis up. In B_i, at q = 0 (see docs/plant-models.md):
//   joint 1 (waist)    axis z through (0, 0, 0)
//   joint 2 (shoulder) axis y through (0, 0, h)          h = shoulder_height_m
//   joint 3 (elbow)    axis y through (0, 0, h + a)      a = upper_arm_m
//   joint 4 (wrist roll)  axis x through (b, 0, h + a)   b = forearm_m (to the wrist centre)
//   joint 5 (wrist pitch) axis y through (b, 0, h + a)
//   joint 6 (wrist roll)  axis x through (b, 0, h + a)
//   tool = fingertip frame T at (b + t, 0, h + a), t = wrist_to_tip_m, with z_T along x_B (the
//   approach direction), x_T along -z_B: the upper arm is vertical, the forearm horizontal.
// The F/T sensor frame S_i is T shifted back by `sensor_to_tip_m` along -z_T, axes parallel to T.

#include "handrig/kinematics/poe.hpp"

#include <array>
#include <cstddef>
#include <numbers>

namespace handrig::hand_description {

inline constexpr std::size_t kFingers{3};
inline constexpr int kFingerJoints{6};
using FingerJoints = kinematics::JointVector<kFingerJoints>;
using FingerChain = kinematics::PoeChain<kFingerJoints>;

struct FingerLinks {
  double shoulder_height_m{0.30};
  double upper_arm_m{0.26};
  double forearm_m{0.26};
  double wrist_to_tip_m{0.10};   ///< wrist centre to the fingertip's centre
  double sensor_to_tip_m{0.04};  ///< F/T sensor frame to the fingertip's centre
};

struct HandGeometry {
  FingerLinks links{};
  double base_radius_m{0.52};
  /// phi_i [rad]: the paper's contact longitudes v_oi = 2pi/3, 0, -2pi/3.
  std::array<double, kFingers> base_angles_rad{2.0 * std::numbers::pi / 3.0, 0.0, -2.0 * std::numbers::pi / 3.0};
  /// Joint limits [rad], K-3S-like ranges (not the datasheet's).
  FingerJoints lower_limits_rad{(FingerJoints{} << -2.97, -1.57, -1.75, -3.14, -2.18, -3.14).finished()};
  FingerJoints upper_limits_rad{(FingerJoints{} << 2.97, 1.92, 2.62, 3.14, 2.18, 3.14).finished()};
};

struct FingerModel {
  FingerChain chain{};      ///< in the finger's base frame B_i
  kinematics::Se3 base_pose_w{};   ///< g_W,B_i
  kinematics::Se3 tip_to_sensor{}; ///< g_T,S: the sensor frame in the fingertip frame
};

using HandModel = std::array<FingerModel, kFingers>;

/// Builds the three fingers' PoE chains and base poses; throws std::invalid_argument on a
/// non-positive length.
HandModel make_hand_model(const HandGeometry& geometry);

/// g_W,T(q) of finger i: base_pose_w * g_st(q).
kinematics::Se3 fingertip_pose_w(const FingerModel& finger, const FingerJoints& q);
/// The same from g_st(q) already computed (kinematics::pose_and_spatial_jacobian, which gives
/// J_s(q) with it for the cost of one).
kinematics::Se3 fingertip_pose_w(const FingerModel& finger, const kinematics::Se3& chain_pose);

/// A contact on the sphere at longitude `longitude_rad` (about W's z) and latitude `latitude_rad`
/// (above the equator). The paper's object coordinates alpha_o = (u_o, v_o) become a site only
/// through object_chart_site.
struct ContactSite {
  double longitude_rad{0.0};
  double latitude_rad{0.0};
};

/// The site of the paper's object coordinates alpha_o = (u_o, v_o) [rad]: longitude v_o,
/// latitude -u_o (u_o > 0 is south: the sign that makes the paper's chart right-handed,
/// docs/manipulation.md "Charts", as manipulation::SphereChart::object has it). The one conversion of
/// (u_o, v_o) to a place on the object: the plant's placement, the emulator's configuration and
/// the optimizer experiment's contacts all go through it.
ContactSite object_chart_site(double u_o_rad, double v_o_rad) noexcept;

/// The sphere's outward unit normal at `site`, in a frame aligned with W at its centre.
kinematics::Vec3 outward_normal(const ContactSite& site) noexcept;

/// The fingertip pose that touches a sphere of radius `object_radius_m` centred at
/// `object_center_w_m` at `site` with the fingertip (radius `fingertip_radius_m`) pressed in by
/// `depth_m`: centre on the outward normal n at R + r_f - depth, z_T = -n, x_T as close to -z_W
/// as the normal allows (the finger's home orientation).
kinematics::Se3 fingertip_pose_for_contact(const kinematics::Vec3& object_center_w_m, double object_radius_m,
                                    double fingertip_radius_m, const ContactSite& site, double depth_m);

/// Joint positions putting each finger's tip at the pose for its contact site, by IK from the home
/// configuration. Throws std::runtime_error if a finger cannot reach its site.
std::array<FingerJoints, kFingers> solve_grasp(const HandModel& hand, const kinematics::Vec3& object_center_w_m,
                                               double object_radius_m, double fingertip_radius_m,
                                               const std::array<ContactSite, kFingers>& sites,
                                               double depth_m);

}  // namespace handrig::hand_description
