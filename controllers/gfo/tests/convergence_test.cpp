// The paper's convergence results as properties of our iterates: Theorem 3 (Phi decreases at
// every iteration of Algorithms 1-4) and Theorem 4 (d2(P(k+1)) <= d2(P(k))^2 for full Newton
// steps near the optimum); and the Newton system they rest on against the matrix objective.
#include "handrig/gfo/solver.hpp"
#include "problem_json.hpp"
#include "test_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

namespace {

using namespace handrig;
using namespace handrig::gfo;

std::vector<gfo_json::ProblemSpec> feasible_fixtures() {
  std::ifstream file(std::string(GFO_TEST_DATA) + "/gfo_reference_cases.json");
  std::stringstream text;
  text << file.rdbuf();
  std::vector<gfo_json::ProblemSpec> out;
  for (const auto& c : nlohmann::json::parse(text.str())) {
    if (c["expected"]["hhm"]["status"] == "optimal") out.push_back(gfo_json::parse_problem(c["problem"]));
  }
  return out;
}

class PhiDecrease : public ::testing::TestWithParam<std::tuple<Algorithm, Representation, DikinNorm>> {};

TEST_P(PhiDecrease, EveryIteration_PhiStrictlyDecreasesUntilRounding) {
  const auto [algorithm, representation, norm] = GetParam();
  for (const gfo_json::ProblemSpec& problem : feasible_fixtures()) {
    Formulation f(gfo_json::models_of(problem), representation);
    ASSERT_TRUE(f.update(problem.contacts, problem.wrench));
    Workspace workspace(f, 6000);
    SolverSettings settings;
    settings.algorithm = algorithm;
    settings.dikin_norm = norm;
    settings.max_iterations = 5000;
    settings.record_history = true;
    const SolveResult result = solve(f, settings, workspace);
    ASSERT_EQ(result.status, SolveStatus::optimal);
    const auto history = workspace.history();
    ASSERT_EQ(static_cast<int>(history.size()), result.iterations);
    for (std::size_t k = 0; k + 1 < history.size(); ++k) {
      // Theorem 3: strict decrease while grad_T Phi != 0; below d2 ~ 1e-7 the change of Phi is
      // ~d2^2, under the rounding of Phi itself.
      const double slack = 1e-13 * std::abs(history[k].phi);
      EXPECT_LT(history[k + 1].phi, history[k].phi + slack) << "iteration " << k;
      if (history[k].d2 > 1e-6) {
        EXPECT_LT(history[k + 1].phi, history[k].phi) << "iteration " << k;
      }
    }
    if (!history.empty()) {
      EXPECT_LE(result.objective, history.back().phi + 1e-13 * std::abs(result.objective));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Algorithms1To4, PhiDecrease,
    ::testing::Combine(::testing::Values(Algorithm::dikin_euclidean, Algorithm::dikin_riemannian,
                                         Algorithm::newton_estimated, Algorithm::newton_recursive),
                       ::testing::Values(Representation::hhm, Representation::bhm),
                       ::testing::Values(DikinNorm::riemannian, DikinNorm::spectral)));

class QuadraticConvergence : public ::testing::TestWithParam<Representation> {};

TEST_P(QuadraticConvergence, FullNewtonStepsNearTheOptimum_SquareD2) {
  // An admissible point near the optimum: between the optimum for C = I and the optimum for
  // another weighting C' (admissible for the same wrench, not optimal for C).
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  std::vector<Contact> contacts = test_grasps::paper_contacts();
  Formulation f(models, GetParam());
  ASSERT_TRUE(f.update(contacts, test_grasps::paper_wrench()));
  Workspace ws(f);
  ASSERT_EQ(solve(f, SolverSettings{}, ws).status, SolveStatus::optimal);
  const Eigen::VectorXd optimum = ws.forces();
  contacts[0].cost_weight = 3.0;
  contacts[2].cost_weight = 0.5;
  Formulation other(models, GetParam());
  ASSERT_TRUE(other.update(contacts, test_grasps::paper_wrench()));
  Workspace other_ws(other);
  ASSERT_EQ(solve(other, SolverSettings{}, other_ws).status, SolveStatus::optimal);
  Eigen::VectorXd x = optimum + 0.05 * (other_ws.forces() - optimum);
  Eigen::VectorXd d(f.force_dim());
  double phi = 0.0, d2 = 0.0;
  ASSERT_TRUE(evaluate_objective(f, ws, x, phi, d2));
  ASSERT_LT(d2, 0.5);
  int checked = 0;
  while (d2 > 1e-7) {
    ASSERT_TRUE(newton_direction(f, ws, x, d));
    x -= d;  // the full step: alpha = 1
    double next_phi = 0.0, next_d2 = 0.0;
    ASSERT_TRUE(evaluate_objective(f, ws, x, next_phi, next_d2));
    EXPECT_LE(next_d2, d2 * d2) << "d2 " << d2 << " -> " << next_d2;
    EXPECT_LT(next_phi, phi);
    d2 = next_d2;
    phi = next_phi;
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

INSTANTIATE_TEST_SUITE_P(BothRepresentations, QuadraticConvergence,
                         ::testing::Values(Representation::hhm, Representation::bhm));

TEST(StoppingRules, PaperTolerance_StopsNoLaterThanTight) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  for (const Algorithm algorithm : kAllAlgorithms) {
    Workspace ws(f);
    SolverSettings tight;
    tight.algorithm = algorithm;
    // From the paper's initial point (the centre ray already holds this grasp's optimum).
    tight.initial_point = InitialPointMethod::gradient;
    SolverSettings paper = tight;
    paper.stopping = StoppingRule::paper;
    const SolveResult a = solve(f, tight, ws);
    const SolveResult b = solve(f, paper, ws);
    EXPECT_EQ(a.status, SolveStatus::optimal) << to_string(algorithm);
    EXPECT_EQ(b.status, SolveStatus::optimal) << to_string(algorithm);
    EXPECT_LE(b.iterations, a.iterations) << to_string(algorithm);
  }
}

}  // namespace

namespace {

// Algorithm 4's inner recursion (the paper's Fig. 12), checked against its defining properties:
// alpha_k(-1) = 0, a strictly increasing sequence, lambda_k(l) > 0 falling to 0, and a limit at
// which phi'(alpha) = d/dalpha Phi(P_k + alpha Delta) vanishes - that derivative taken here by
// central differences of Phi itself along the step the solver took, not by the solver's formula.
TEST(StepRecursion, FirstStepOfThePaperProblem_IncreasesToTheLineMinimum) {
  for (const Representation representation : {Representation::hhm, Representation::bhm}) {
    Formulation f(std::vector<ContactModel>(3, ContactModel::point_with_friction), representation);
    ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
    Workspace workspace(f, 100);
    SolverSettings settings;
    settings.algorithm = Algorithm::newton_recursive;
    settings.record_history = true;
    settings.initial_point = InitialPointMethod::gradient;  // the paper's, as in its Fig. 12
    const SolveResult result = solve(f, settings, workspace);
    ASSERT_EQ(result.status, SolveStatus::optimal);
    std::vector<StepRecursionRecord> first;
    for (const StepRecursionRecord& r : workspace.step_recursion()) {
      if (r.iteration == 0) first.push_back(r);
    }
    ASSERT_GE(first.size(), 3U);
    EXPECT_EQ(first.front().inner, -1);
    EXPECT_EQ(first.front().alpha, 0.0);
    for (std::size_t l = 1; l < first.size(); ++l) {
      EXPECT_EQ(first[l].inner, first[l - 1].inner + 1);
      // Strictly while the step is above rounding; the recursion stops when it is not.
      if (first[l - 1].lambda > 1e-10) {
        EXPECT_GT(first[l].alpha, first[l - 1].alpha) << "l = " << first[l].inner;
        EXPECT_LT(first[l].lambda, first[l - 1].lambda) << "l = " << first[l].inner;
      } else {
        EXPECT_GE(first[l].alpha, first[l - 1].alpha) << "l = " << first[l].inner;
      }
      EXPECT_GE(first[l].lambda, -1e-9) << "l = " << first[l].inner;
    }
    EXPECT_LT(first.back().lambda, 1e-6 * first.front().lambda);
    const double alpha_star = first.back().alpha;
    ASSERT_FALSE(workspace.history().empty());
    EXPECT_DOUBLE_EQ(workspace.history()[0].step, alpha_star);  // taken whole: no halving

    // x(0) and x(1), from the same solve stopped after 0 and 1 iterations (deterministic).
    SolverSettings capped = settings;
    capped.record_history = false;
    capped.max_iterations = 0;
    (void)solve(f, capped, workspace);
    const Eigen::VectorXd x0 = workspace.forces();
    capped.max_iterations = 1;
    (void)solve(f, capped, workspace);
    const Eigen::VectorXd direction = (workspace.forces() - x0) / alpha_star;
    auto phi_at = [&](double alpha) {
      double phi = 0.0;
      double d2 = 0.0;
      EXPECT_TRUE(evaluate_objective(f, workspace, x0 + alpha * direction, phi, d2)) << alpha;
      return phi;
    };
    const double h = 1e-5;
    const double slope_at_start = (phi_at(h) - phi_at(0.0)) / h;
    const double slope_at_limit = (phi_at(alpha_star + h) - phi_at(alpha_star - h)) / (2.0 * h);
    EXPECT_LT(slope_at_start, 0.0);
    EXPECT_LT(std::abs(slope_at_limit), 1e-4 * std::abs(slope_at_start))
        << "phi'(alpha*) " << slope_at_limit << ", phi'(0) " << slope_at_start;
    std::printf("%s: Algorithm 4's first step: alpha* = %.6f after %zu terms, lambda(-1) = %.4f\n",
                representation == Representation::hhm ? "hhm" : "bhm", alpha_star, first.size() - 1,
                first.front().lambda);
  }
}

// The closed-form HHM kernels (a Lorentz cone's barrier, det H = x^T J x) against the matrix
// objective Phi(P(x)) of Formulation::objective_of_matrix, which takes log det from a Cholesky
// factor: the value, and along the Newton direction d (in the null space of G) the slope g.d
// and the curvature d^T H d, both d2^2, from central differences of that objective. Points at
// 30%, 90% and 99% of the way to the boundary of every cone, point and soft contacts.
TEST(NewtonSystem, HhmClosedForms_AgreeWithTheMatrixObjective) {
  std::vector<Contact> contacts = test_grasps::paper_contacts();
  contacts[1].model = ContactModel::soft_finger;
  contacts[1].mu_torsion_m = 0.02;
  std::vector<ContactModel> models;
  for (const Contact& c : contacts) models.push_back(c.model);
  Formulation f(models, Representation::hhm);
  ASSERT_TRUE(f.update(contacts, test_grasps::paper_wrench()));
  Workspace ws(f);
  Eigen::VectorXd flat(f.flat_dim());
  auto matrix_phi = [&](const Eigen::VectorXd& x) {
    f.matrix_of_forces(x, flat);
    return f.objective_of_matrix(flat);
  };
  std::mt19937 rng(20040901);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const double ratio : {0.3, 0.9, 0.99}) {
    for (int trial = 0; trial < 5; ++trial) {
      // x3 = 1 N and the friction components at `ratio` of the cone's boundary: pcwf
      // |(x1, x2)| < mu x3, soft |(x1 / mu, x2 / mu, x4 / mu_t)| < x3.
      Eigen::VectorXd x = Eigen::VectorXd::Zero(f.force_dim());
      for (std::size_t i = 0; i < contacts.size(); ++i) {
        const ContactBlock& block = f.blocks()[i];
        const bool soft = block.model == ContactModel::soft_finger;
        Eigen::Vector3d u(normal(rng), normal(rng), soft ? normal(rng) : 0.0);
        u *= ratio / u.norm();
        const double mu = contacts[i].mu;
        x(block.x_offset + 2) = 1.0;
        x(block.x_offset + 0) = mu * u(0);
        x(block.x_offset + 1) = mu * u(1);
        if (soft) x(block.x_offset + 3) = contacts[i].mu_torsion_m * u(2);
      }
      double phi = 0.0;
      double d2 = 0.0;
      ASSERT_TRUE(evaluate_objective(f, ws, x, phi, d2)) << ratio;
      EXPECT_NEAR(phi, matrix_phi(x), 1e-12 * (1.0 + std::abs(phi))) << ratio;
      Eigen::VectorXd d(f.force_dim());
      ASSERT_TRUE(newton_direction(f, ws, x, d)) << ratio;
      ASSERT_GT(d2, 0.0);
      const double h = 1e-3 / d2;  // a step of 1e-3 in the Hessian's norm
      const Eigen::VectorXd plus_x = x + h * d;
      const Eigen::VectorXd minus_x = x - h * d;
      const double plus = matrix_phi(plus_x);
      const double minus = matrix_phi(minus_x);
      const double slope = (plus - minus) / (2.0 * h);
      const double curvature = (plus - 2.0 * matrix_phi(x) + minus) / (h * h);
      EXPECT_NEAR(slope, d2 * d2, 1e-5 * d2 * d2) << ratio;
      EXPECT_NEAR(curvature, d2 * d2, 1e-5 * d2 * d2) << ratio;
    }
  }
}

}  // namespace
