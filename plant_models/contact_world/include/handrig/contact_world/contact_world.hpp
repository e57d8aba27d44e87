#pragma once
// The grasped object and the fingertips in the Open Dynamics Engine (ODE 0.16, double precision).
//
// World frame W: z up, gravity along -z. The object is a free solid sphere. Each fingertip is a
// hemisphere of radius r_f whose centre is the fingertip frame's origin; it is a KINEMATIC body: it
// follows the pose the finger's joints give it (set_fingertip_target) and is not pushed back by
// the contact. The fingertip geometry is a full sphere in ODE: its back half lies inside the
// finger's last link, where the object cannot reach without first touching the dome.
//
// Contact: one point per object-fingertip pair (sphere-sphere), compliant in the normal direction
// with a spring k [N/m] and damper c [N s/m] mapped to ODE's per-contact ERP and CFM for the step
// h:  ERP = h k / (h k + c),  CFM = 1 / (h k + c).  Coulomb friction with coefficient mu; see
// FrictionModel for how the cone is approximated.
// Deterministic: ODE's direct (Dantzig) LCP solver dWorldStep is used, never the randomised
// QuickStep, and collisions are tested pair by pair in a fixed order, without a space.

#include "handrig/kinematics/se3.hpp"

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <memory>

namespace handrig::contact_world {

/// How the Coulomb cone ||f_t|| <= mu f_n is approximated by ODE's LCP, which bounds friction
/// along two tangent directions, each by mu times the normal force of the same solve
/// (dContactApprox1, the normal-force-scaled pyramid; never ODE's default box with a constant
/// bound).
enum class FrictionModel : std::uint8_t {
  /// Pyramid along ODE's arbitrary tangent directions: up to sqrt(2) mu f_n along its diagonals.
  pyramid,
  /// Pyramid with mu / sqrt(2): inscribed in the cone, never exceeds it, up to 29 % too weak.
  inscribed_pyramid,
  /// Pyramid with its first axis aligned to the friction force of the previous step (or, if there
  /// was none, to the tangential slip velocity). The force then lies along an axis of the pyramid,
  /// where the pyramid's bound equals the cone's, so the bound is mu f_n to within the force's
  /// turn in one step. The default.
  aligned_pyramid,
};

struct ContactSurfaceParams {
  double friction_coefficient{0.5};  ///< mu (paper: 0.5)
  double stiffness_n_per_m{3.0e4};   ///< k: normal spring of the fingertip skin
  double damping_n_s_per_m{150.0};   ///< c: normal damper (critical for 0.6 kg is 268)
  FrictionModel friction_model{FrictionModel::aligned_pyramid};
  /// Torsional (spinning) friction: the moment about the contact normal the contact can hold per
  /// newton of normal force [m], |m_n| <= torsion_friction_m f_n (the soft-finger model's mu_t;
  /// ODE's spinning friction rhoN). 0: none, a point contact, as the paper's plant has.
  double torsion_friction_m{0.0};
};

struct ContactWorldConfig {
  double object_radius_m{0.122};  ///< paper's experiments: 122 mm; its simulation: 110 mm
  double object_mass_kg{0.6};     ///< paper: 600 g (5.88 N)
  double gravity_m_per_s2{9.81};  ///< along -z of W
  std::size_t fingertip_count{3};
  double fingertip_radius_m{0.02};
  int substeps{1};  ///< ODE steps per step() call: h = dt / substeps
  ContactSurfaceParams surface{};
};

/// A rigid body's state in W: position of the centre of mass [m], orientation (body to W),
/// linear velocity of the centre [m/s] and angular velocity [rad/s], both in W coordinates.
struct RigidBodyState {
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d linear_velocity_m_per_s{Eigen::Vector3d::Zero()};
  Eigen::Vector3d angular_velocity_rad_per_s{Eigen::Vector3d::Zero()};
};

/// The contact between the object and one fingertip after a step.
struct ContactSample {
  bool active{false};
  Eigen::Vector3d point_w_m{Eigen::Vector3d::Zero()};  ///< contact point in W [m]
  /// Unit normal in W, from the fingertip towards the object: the direction of the normal force
  /// the fingertip exerts on the object.
  Eigen::Vector3d normal_w{Eigen::Vector3d::Zero()};
  double depth_m{0.0};  ///< interpenetration [m], >= 0
  /// Total contact force on the object in W [N] (normal + friction), averaged over the sub-steps
  /// (read from ODE's joint feedback); the fingertip feels its opposite at point_w_m.
  Eigen::Vector3d force_on_object_w_n{Eigen::Vector3d::Zero()};
};

enum class StepStatus : std::uint8_t { ok, invalid_argument };

/// One ODE world with the object and the fingertips. Allocates at construction; step() reuses
/// ODE's step memory arena and the joint group, and allocates nothing itself.
class ContactWorld {
 public:
  /// Throws std::invalid_argument on a bad configuration.
  explicit ContactWorld(const ContactWorldConfig& config);
  ~ContactWorld();
  ContactWorld(const ContactWorld&) = delete;
  ContactWorld& operator=(const ContactWorld&) = delete;
  ContactWorld(ContactWorld&&) noexcept;
  ContactWorld& operator=(ContactWorld&&) noexcept;

  [[nodiscard]] const ContactWorldConfig& config() const noexcept;

  void set_object_state(const RigidBodyState& state);
  [[nodiscard]] RigidBodyState object_state() const;

  /// Places fingertip i at pose_w (fingertip frame in W) at rest and forgets its last contact,
  /// e.g. at set-up.
  void set_fingertip_pose(std::size_t i, const kinematics::Se3& pose_w);
  /// The pose fingertip i must have at the end of the next step(); during the step it moves there
  /// with constant linear and angular velocity, which ODE's contacts see.
  void set_fingertip_target(std::size_t i, const kinematics::Se3& pose_w);
  /// A disabled fingertip takes no part in collisions (a finger moved out of the way).
  void set_fingertip_enabled(std::size_t i, bool enabled);
  [[nodiscard]] kinematics::Se3 fingertip_pose(std::size_t i) const;

  /// Advances by dt_s [s] in `substeps` ODE steps.
  StepStatus step(double dt_s) noexcept;
  [[nodiscard]] double time_s() const noexcept;
  [[nodiscard]] const ContactSample& contact(std::size_t i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handrig::contact_world
