// Infeasible grasps: the certificate an infeasible solve returns must prove what it claims.
// y is a wrench-space functional with y.w > 0 and y.(G_i x_i) <= 0 for every x_i in contact i's
// cone K_i, i.e. -G_i^T y in the dual cone K_i*. For K = {x3 >= sqrt((x1^2 + x2^2)/mu^2 +
// x4^2/mu_t^2)} the dual cone is K* = {z3 >= sqrt(mu^2 (z1^2 + z2^2) + mu_t^2 z4^2)} (by
// Cauchy-Schwarz on the scaled components), checked here without the optimizer's help.
#include "handrig/gfo/solver.hpp"
#include "problem_json.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace {

using namespace handrig;

TEST(Certificates, EveryReturnedCertificate_SeparatesTheWrenchFromTheReachableCone) {
  std::ifstream file(std::string(GFO_TEST_DATA) + "/gfo_reference_cases.json");
  std::stringstream text;
  text << file.rdbuf();
  int certificates = 0;
  int infeasible = 0;
  for (const auto& c : nlohmann::json::parse(text.str())) {
    if (c["expected"]["hhm"]["status"] != "infeasible") continue;
    const gfo_json::ProblemSpec problem = gfo_json::parse_problem(c["problem"]);
    for (const gfo::Representation rep : {gfo::Representation::hhm, gfo::Representation::bhm}) {
      for (const gfo::Algorithm algorithm : gfo::kAllAlgorithms) {
        SCOPED_TRACE(std::string(c["name"]) + " " + std::string(gfo::to_string(algorithm)));
        gfo::Formulation f(gfo_json::models_of(problem), rep);
        ASSERT_TRUE(f.update(problem.contacts, problem.wrench));
        gfo::Workspace ws(f);
        gfo::SolverSettings s;
        s.algorithm = algorithm;
        const gfo::SolveResult r = gfo::solve(f, s, ws);
        ASSERT_EQ(r.status, gfo::SolveStatus::infeasible);
        ++infeasible;
        if (!r.has_certificate) continue;
        ++certificates;
        const gfo::Wrench& y = r.certificate;
        EXPECT_GT(y.dot(problem.wrench), 1e-9);
        for (std::size_t i = 0; i < problem.contacts.size(); ++i) {
          const gfo::ContactBlock& block = f.blocks()[i];
          const Eigen::VectorXd z = -(f.grasp_map().middleCols(block.x_offset, block.force_dim).transpose() * y);
          const gfo::Contact& contact = problem.contacts[i];
          double radius2 = contact.mu * contact.mu * (z(0) * z(0) + z(1) * z(1));
          if (block.force_dim == 4) radius2 += contact.mu_torsion_m * contact.mu_torsion_m * z(3) * z(3);
          EXPECT_GE(z(2) + 1e-9, std::sqrt(radius2)) << "contact " << i;
        }
      }
    }
  }
  EXPECT_GE(infeasible, 24);
  EXPECT_GE(certificates, 12);  // every range failure, and the dual's rays
}

}  // namespace
