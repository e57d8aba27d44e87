#pragma once
// Grasps used by several tests, built from their geometric description (not from the code under
// test): the paper's simulation problem (Section VIII-A) and small variations of it.
#include "handrig/gfo/formulation.hpp"
#include "handrig/gfo/grasp.hpp"
#include "handrig/gfo/solver.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace handrig::gfo::test_grasps {

/// A point of the sphere c(u, v) = R (cos u cos v, cos u sin v, sin u) with its inward normal.
inline Contact sphere_contact(double radius_m, double u, double v, ContactModel model, double mu,
                              double mu_t = 0.0) {
  Contact c;
  const Eigen::Vector3d outward(std::cos(u) * std::cos(v), std::cos(u) * std::sin(v), std::sin(u));
  c.position_m = radius_m * outward;
  c.normal = -outward;
  c.model = model;
  c.mu = mu;
  c.mu_torsion_m = mu_t;
  return c;
}

/// Section VIII-A: R = 110 mm, mu = 0.5, alpha_o = (0, 2pi/3), (0, 0), (0, -2pi/3), pcwf.
inline std::vector<Contact> paper_contacts(double radius_m = 0.110, double v_offset = 0.0) {
  const double pi = std::numbers::pi;
  std::vector<Contact> contacts;
  for (const double v : {2.0 * pi / 3.0, 0.0, -2.0 * pi / 3.0}) {
    contacts.push_back(sphere_contact(radius_m, 0.0, v + v_offset, ContactModel::point_with_friction, 0.5));
  }
  return contacts;
}

/// f_o = (0, 0, -5.88, 0, 0, 0) N: a 600 g object's weight.
inline Wrench paper_wrench() {
  Wrench w = Wrench::Zero();
  w(2) = -5.88;
  return w;
}

/// Algorithm 5 on the paper's grasp (point contacts) with contacts 0 and 1 limited to 4.5 N,
/// below their unconstrained 5.05 N, so both limits are active at the optimum. The formulation
/// is sized, not yet updated.
struct TwoLimitedPaperGrasp {
  explicit TwoLimitedPaperGrasp(Representation representation)
      : f(std::vector<ContactModel>(3, ContactModel::point_with_friction), representation), ws(f, 0, 2) {
    settings.algorithm = Algorithm::interior_point;
  }
  Formulation f;
  Workspace ws;
  SolverSettings settings{};
  std::array<ForceInequality, 2> limits{normal_force_limit(0, 4.5), normal_force_limit(1, 4.5)};
};

}  // namespace handrig::gfo::test_grasps
