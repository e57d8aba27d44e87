#pragma once
// The grasp as the optimizer sees it: contacts on the object, their friction models, and the
// wrench the contact forces must exert. Everything here is in the OBJECT frame, SI units.

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <string_view>

namespace handrig::gfo {

/// Contact model of one fingertip contact (paper, eqs. 2-3).
enum class ContactModel : std::uint8_t {
  /// Point contact with friction: 3 force components (2 tangential, 1 normal).
  point_with_friction,
  /// Soft finger: 4 components (2 tangential, 1 normal, 1 torsional moment about the normal).
  soft_finger,
};

/// Number of force components l of a contact model: 3 (pcwf) or 4 (soft).
constexpr int force_components(ContactModel model) {
  return model == ContactModel::point_with_friction ? 3 : 4;
}

std::string_view to_string(ContactModel model);

/// Input limits. Beyond them a value is refused as invalid input, with the limit named
/// (describe()), rather than solved into a false verdict by overflow or into memory exhaustion.
/// A grasp's workspace holds the dense reduced coordinates of the paper's initial-point methods,
/// (3k)^2 numbers several times over: 500 contacts take about 100 MB.
inline constexpr int kMaxContacts = 500;
/// |position| per component [m]: no hand grasps an object a kilometre from its origin.
inline constexpr double kMaxPositionM = 1e3;
/// |wrench| per component [N, N m].
inline constexpr double kMaxWrenchMagnitude = 1e9;
/// mu (dimensionless) and mu_t [m].
inline constexpr double kMaxFrictionCoefficient = 1e3;
/// cost_weight range (dimensionless, C_i = c I).
inline constexpr double kMinCostWeight = 1e-6;
inline constexpr double kMaxCostWeight = 1e6;

/// One contact between a fingertip and the object.
struct Contact {
  /// Contact point in the object frame [m].
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};
  /// Contact normal in the object frame, pointing INTO the object (the direction in which the
  /// normal force acts on the object). Any finite non-zero length: only its direction is used
  /// (normalized without overflow, so [-1e300, 0, 0] is the same normal as [-1, 0, 0]).
  Eigen::Vector3d normal{Eigen::Vector3d::UnitZ()};
  ContactModel model{ContactModel::point_with_friction};
  /// Coulomb friction coefficient (dimensionless, > 0): |tangential| < mu * normal.
  double mu{0.5};
  /// Torsional friction coefficient of a soft contact [m] (> 0): |torsion| < mu_t * normal.
  double mu_torsion_m{0.0};
  /// If set, the first tangent axis t1 of the contact frame is `tangent` made orthogonal to the
  /// normal; otherwise it is built from the world axis least aligned with the normal.
  bool has_tangent{false};
  Eigen::Vector3d tangent{Eigen::Vector3d::Zero()};
  /// Weight c of this contact in the objective: C_i = c * I (paper eq. 12), > 0.
  double cost_weight{1.0};
};

/// A wrench in the object frame: force [N] (rows 0-2), then torque about the object origin [N m]
/// (rows 3-5).
using Wrench = Eigen::Matrix<double, 6, 1>;

/// What is wrong with an input, if anything. The cyclic path gets this as a value, never an
/// exception, so that a bad reading cannot crash a 1 kHz loop.
enum class InputError : std::uint8_t {
  none,
  wrong_contact_count,
  model_changed,
  non_finite_position,
  non_finite_normal,
  zero_normal,
  non_finite_tangent,
  tangent_parallel_to_normal,
  non_positive_mu,
  non_positive_torsional_mu,
  non_positive_cost_weight,
  non_finite_wrench,
  too_many_contacts,
  position_out_of_range,
  wrench_out_of_range,
  friction_out_of_range,
  cost_weight_out_of_range,
  /// A force inequality (solver.hpp) names no contact of the grasp, or has a non-finite
  /// coefficient or bound.
  invalid_force_inequality,
  /// A normal-force limit (normal_force_limit, "max_normal_force") that is not > 0: the normal
  /// force inside a friction cone is > 0, so such a limit admits no force at all.
  non_positive_normal_force_limit,
};

struct InputCheck {
  InputError error{InputError::none};
  /// Index of the offending contact (for a force inequality: the contact it names), or -1 when
  /// the error is not about one contact.
  int contact_index{-1};
  explicit operator bool() const { return error == InputError::none; }
};

/// A short English description of an input error (static storage, safe in the loop).
std::string_view describe(InputError error);

/// Checks one contact's values (finite, positive coefficients, usable normal and tangent).
InputError check_contact(const Contact& contact);

/// The contact frame R = [t1 t2 n] (columns, object frame): n is the unit inward normal, t1 the
/// first tangent (see Contact::tangent), t2 = n x t1. Requires check_contact(contact) == None.
Eigen::Matrix3d contact_frame(const Contact& contact);

/// How far a contact force lies inside its friction cone [N]: x3 - sqrt((x1^2 + x2^2) / mu^2)
/// for a point contact, x3 - sqrt((x1^2 + x2^2) / mu^2 + x4^2 / mu_t^2) for a soft one, with x
/// the contact-frame components (t1, t2, normal [N], torsion [N m]) as Workspace::forces() holds
/// them. > 0 strictly inside: what a solver's answer must satisfy at every contact.
double cone_margin(const Contact& contact, const Eigen::Ref<const Eigen::VectorXd>& components);

}  // namespace handrig::gfo
