// The paper's simulation grasp (Sec. VIII-A: three point contacts with friction on a 110 mm
// sphere at v = 2 pi / 3, 0, -2 pi / 3, mu = 0.5, a 600 g object's weight) solved through the
// installed package, built with this project's own flags (none of handrig's). Prints the status,
// the objective and each contact's force for the test to compare with the independent reference.
#include <handrig/gfo/formulation.hpp>
#include <handrig/gfo/solver.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

int main() {
  using namespace handrig::gfo;
  std::vector<Contact> contacts;
  for (const double v : {2.0 * std::numbers::pi / 3.0, 0.0, -2.0 * std::numbers::pi / 3.0}) {
    Contact c;
    c.position_m = 0.110 * Eigen::Vector3d{std::cos(v), std::sin(v), 0.0};
    c.normal = -Eigen::Vector3d{std::cos(v), std::sin(v), 0.0};
    c.mu = 0.5;
    contacts.push_back(c);
  }
  Wrench weight = Wrench::Zero();
  weight(2) = -5.88;
  const std::vector<ContactModel> models(contacts.size(), ContactModel::point_with_friction);
  Formulation formulation{models, Representation::hhm};
  if (const InputCheck check = formulation.update(contacts, weight); !check) {
    std::fprintf(stderr, "paper_grasp: the grasp was refused\n");
    return 2;
  }
  Workspace workspace{formulation};
  const SolveResult result = solve(formulation, SolverSettings{}, workspace);
  std::printf("status %s\nobjective %.17g\n", std::string{to_string(result.status)}.c_str(), result.objective);
  const Eigen::VectorXd& x = workspace.forces();
  for (Eigen::Index i = 0; i < x.size(); ++i) std::printf("x %.17g\n", x(i));
  return result.status == SolveStatus::optimal ? 0 : 1;
}
