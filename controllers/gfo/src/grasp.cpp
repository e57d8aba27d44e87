#include "handrig/gfo/grasp.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace handrig::gfo {

std::string_view to_string(ContactModel model) {
  return model == ContactModel::PointWithFriction ? "pcwf" : "soft";
}

std::string_view describe(InputError error) {
  switch (error) {
    case InputError::None: return "no error";
    case InputError::WrongContactCount: return "number of contacts differs from the set-up";
    case InputError::ModelChanged: return "contact model differs from the set-up";
    case InputError::NonFinitePosition: return "position is not finite";
    case InputError::NonFiniteNormal: return "normal is not finite";
    case InputError::ZeroNormal: return "normal is zero";
    case InputError::NonFiniteTangent: return "tangent is not finite";
    case InputError::TangentParallelToNormal: return "tangent is parallel to the normal";
    case InputError::NonPositiveMu: return "mu must be finite and > 0";
    case InputError::NonPositiveTorsionalMu: return "mu_t must be finite and > 0 for a soft contact";
    case InputError::NonPositiveCostWeight: return "cost_weight must be finite and > 0";
    case InputError::NonFiniteWrench: return "wrench is not finite";
    case InputError::TooManyContacts: return "more than 500 contacts (kMaxContacts)";
    case InputError::PositionOutOfRange: return "position component beyond 1e3 m (kMaxPositionM)";
    case InputError::WrenchOutOfRange: return "wrench component beyond 1e9 N or N m (kMaxWrenchMagnitude)";
    case InputError::FrictionOutOfRange: return "mu or mu_t above 1e3 (kMaxFrictionCoefficient)";
    case InputError::CostWeightOutOfRange: return "cost_weight outside [1e-6, 1e6] (kMinCostWeight, kMaxCostWeight)";
    case InputError::InvalidForceInequality:
      return "force inequality names no contact of the grasp or is not finite";
    case InputError::NonPositiveNormalForceLimit: return "max_normal_force must be finite and > 0";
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
  if (!contact.position_m.allFinite()) return InputError::NonFinitePosition;
  if (contact.position_m.cwiseAbs().maxCoeff() > kMaxPositionM) return InputError::PositionOutOfRange;
  if (!contact.normal.allFinite()) return InputError::NonFiniteNormal;
  if (!(contact.normal.cwiseAbs().maxCoeff() >= std::numeric_limits<double>::min())) {
    return InputError::ZeroNormal;
  }
  if (!(std::isfinite(contact.mu) && contact.mu > 0.0)) return InputError::NonPositiveMu;
  if (contact.mu > kMaxFrictionCoefficient) return InputError::FrictionOutOfRange;
  if (contact.model == ContactModel::SoftFinger) {
    if (!(std::isfinite(contact.mu_torsion_m) && contact.mu_torsion_m > 0.0)) {
      return InputError::NonPositiveTorsionalMu;
    }
    if (contact.mu_torsion_m > kMaxFrictionCoefficient) return InputError::FrictionOutOfRange;
  }
  if (!(std::isfinite(contact.cost_weight) && contact.cost_weight > 0.0)) {
    return InputError::NonPositiveCostWeight;
  }
  if (contact.cost_weight < kMinCostWeight || contact.cost_weight > kMaxCostWeight) {
    return InputError::CostWeightOutOfRange;
  }
  if (contact.has_tangent) {
    if (!contact.tangent.allFinite()) return InputError::NonFiniteTangent;
    const Eigen::Vector3d n = direction_of(contact.normal);
    const Eigen::Vector3d tangent = direction_of(contact.tangent);
    const Eigen::Vector3d t = tangent - tangent.dot(n) * n;
    if (!(t.norm() >= kMinDirectionNorm)) return InputError::TangentParallelToNormal;
  }
  return InputError::None;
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
  if (contact.model == ContactModel::SoftFinger) {
    tangential += x(3) * x(3) / (contact.mu_torsion_m * contact.mu_torsion_m);
  }
  return x(2) - std::sqrt(tangential);
}

}  // namespace handrig::gfo
