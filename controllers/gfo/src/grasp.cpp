#include "handrig/gfo/grasp.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace handrig::gfo {

std::string_view to_string(ContactModel model) {
  return model == ContactModel::point_with_friction ? "pcwf" : "soft";
}

std::string_view describe(InputError error) {
  switch (error) {
    case InputError::none: return "no error";
    case InputError::wrong_contact_count: return "number of contacts differs from the set-up";
    case InputError::model_changed: return "contact model differs from the set-up";
    case InputError::non_finite_position: return "position is not finite";
    case InputError::non_finite_normal: return "normal is not finite";
    case InputError::zero_normal: return "normal is zero";
    case InputError::non_finite_tangent: return "tangent is not finite";
    case InputError::tangent_parallel_to_normal: return "tangent is parallel to the normal";
    case InputError::non_positive_mu: return "mu must be finite and > 0";
    case InputError::non_positive_torsional_mu: return "mu_t must be finite and > 0 for a soft contact";
    case InputError::non_positive_cost_weight: return "cost_weight must be finite and > 0";
    case InputError::non_finite_wrench: return "wrench is not finite";
    case InputError::too_many_contacts: return "more than 500 contacts (kMaxContacts)";
    case InputError::position_out_of_range: return "position component beyond 1e3 m (kMaxPositionM)";
    case InputError::wrench_out_of_range: return "wrench component beyond 1e9 N or N m (kMaxWrenchMagnitude)";
    case InputError::friction_out_of_range: return "mu or mu_t above 1e3 (kMaxFrictionCoefficient)";
    case InputError::cost_weight_out_of_range: return "cost_weight outside [1e-6, 1e6] (kMinCostWeight, kMaxCostWeight)";
    case InputError::invalid_force_inequality:
      return "force inequality names no contact of the grasp or is not finite";
    case InputError::non_positive_normal_force_limit: return "max_normal_force must be finite and > 0";
  }
  return "unknown error";
}

namespace {
// Below this length (relative) an orthogonalized tangent carries no direction we can trust.
constexpr double kMinDirectionNorm = 1e-12;

// The unit vector along v, computed from v divided by its largest component first, so that
// neither 1e300 nor 1e-300 over- or underflows in the squared norm. v must be finite.
Eigen::Vector3d direction_of(const Eigen::Vector3d& v) {
  const double largest = v.cwiseAbs().maxCoeff();
  if (!(largest > 0.0)) return Eigen::Vector3d::Zero();
  return (v / largest).normalized();
}
}  // namespace

InputError check_contact(const Contact& contact) {
  if (!contact.position_m.allFinite()) return InputError::non_finite_position;
  if (contact.position_m.cwiseAbs().maxCoeff() > kMaxPositionM) return InputError::position_out_of_range;
  if (!contact.normal.allFinite()) return InputError::non_finite_normal;
  if (!(contact.normal.cwiseAbs().maxCoeff() >= std::numeric_limits<double>::min())) {
    return InputError::zero_normal;
  }
  if (!(std::isfinite(contact.mu) && contact.mu > 0.0)) return InputError::non_positive_mu;
  if (contact.mu > kMaxFrictionCoefficient) return InputError::friction_out_of_range;
  if (contact.model == ContactModel::soft_finger) {
    if (!(std::isfinite(contact.mu_torsion_m) && contact.mu_torsion_m > 0.0)) {
      return InputError::non_positive_torsional_mu;
    }
    if (contact.mu_torsion_m > kMaxFrictionCoefficient) return InputError::friction_out_of_range;
  }
  if (!(std::isfinite(contact.cost_weight) && contact.cost_weight > 0.0)) {
    return InputError::non_positive_cost_weight;
  }
  if (contact.cost_weight < kMinCostWeight || contact.cost_weight > kMaxCostWeight) {
    return InputError::cost_weight_out_of_range;
  }
  if (contact.has_tangent) {
    if (!contact.tangent.allFinite()) return InputError::non_finite_tangent;
    const Eigen::Vector3d n = direction_of(contact.normal);
    const Eigen::Vector3d tangent = direction_of(contact.tangent);
    const Eigen::Vector3d t = tangent - tangent.dot(n) * n;
    if (!(t.norm() >= kMinDirectionNorm)) return InputError::tangent_parallel_to_normal;
  }
  return InputError::none;
}

Eigen::Matrix3d contact_frame(const Contact& contact) {
  const Eigen::Vector3d n = direction_of(contact.normal);
  Eigen::Vector3d seed;
  if (contact.has_tangent) {
    seed = direction_of(contact.tangent);
  } else {
    // The world axis least aligned with n gives the best-conditioned tangent; ties go to the
    // first axis so the frame is a deterministic function of the normal.
    Eigen::Index axis = 0;
    n.cwiseAbs().minCoeff(&axis);
    seed = Eigen::Vector3d::Unit(axis);
  }
  const Eigen::Vector3d t1 = (seed - seed.dot(n) * n).normalized();
  Eigen::Matrix3d frame;
  frame.col(0) = t1;
  frame.col(1) = n.cross(t1);
  frame.col(2) = n;
  return frame;
}

double cone_margin(const Contact& contact, const Eigen::Ref<const Eigen::VectorXd>& x) {
  double tangential = (x(0) * x(0) + x(1) * x(1)) / (contact.mu * contact.mu);
  if (contact.model == ContactModel::soft_finger) {
    tangential += x(3) * x(3) / (contact.mu_torsion_m * contact.mu_torsion_m);
  }
  return x(2) - std::sqrt(tangential);
}

}  // namespace handrig::gfo
