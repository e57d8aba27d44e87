// All six algorithms, in both representations, against the independent numpy/cvxopt reference
// (tests/reference/gfo_reference.py -> data/gfo_reference_cases.json).
#include "handrig/gfo/solver.hpp"
#include "problem_json.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace {

using namespace handrig;
using nlohmann::json;

json load_cases() {
  std::ifstream file(std::string(GFO_TEST_DATA) + "/gfo_reference_cases.json");
  std::stringstream text;
  text << file.rdbuf();
  return json::parse(text.str());
}

struct Case {
  std::string name;
  gfo_json::ProblemSpec problem;
  json expected;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  const json all = load_cases();
  for (const json& c : all) {
    out.push_back({c["name"], gfo_json::parse_problem(c["problem"]), c["expected"]});
  }
  return out;
}

class ReferenceCases : public ::testing::TestWithParam<std::tuple<gfo::Algorithm, gfo::Representation>> {};

TEST_P(ReferenceCases, Solve_MatchesReferenceOptimumOrInfeasibility) {
  const auto [algorithm, representation] = GetParam();
  const std::vector<Case> all = cases();
  ASSERT_GE(all.size(), 20u);
  int optimal_cases = 0;
  int infeasible_cases = 0;
  for (const Case& c : all) {
    SCOPED_TRACE(c.name);
    const json& expected = c.expected[std::string(gfo::to_string(representation))];
    gfo::Formulation formulation(gfo_json::models_of(c.problem), representation);
    ASSERT_TRUE(formulation.update(c.problem.contacts, c.problem.wrench));
    gfo::Workspace workspace(formulation);
    gfo::SolverSettings settings;
    settings.algorithm = algorithm;
    if (algorithm == gfo::Algorithm::dikin_euclidean) settings.max_iterations = 5000;
    const gfo::SolveResult result = gfo::solve(formulation, settings, workspace);
    if (expected["status"] == "infeasible") {
      ++infeasible_cases;
      EXPECT_EQ(result.status, gfo::SolveStatus::infeasible);
      EXPECT_NE(result.reason, gfo::SolveReason::none);
      continue;
    }
    ++optimal_cases;
    ASSERT_EQ(result.status, gfo::SolveStatus::optimal) << gfo::to_string(result.status);
    const double objective = expected["objective"];
    EXPECT_NEAR(result.objective, objective, 1e-9 * std::abs(objective));
    EXPECT_LT(result.residual, 1e-9);
    const Eigen::VectorXd& x = workspace.forces();
    for (std::size_t i = 0; i < c.problem.contacts.size(); ++i) {
      const gfo::ContactBlock& block = formulation.blocks()[i];
      const std::vector<double> xi = expected["contacts"][i]["x"];
      ASSERT_EQ(static_cast<int>(xi.size()), block.force_dim);
      for (int j = 0; j < block.force_dim; ++j) {
        EXPECT_NEAR(x(block.x_offset + j), xi[static_cast<std::size_t>(j)], 1e-7)
            << "contact " << i << " component " << j;
      }
    }
  }
  EXPECT_GE(optimal_cases, 20);
  EXPECT_GE(infeasible_cases, 3);
}

INSTANTIATE_TEST_SUITE_P(
    AllAlgorithms, ReferenceCases,
    ::testing::Combine(::testing::ValuesIn(gfo::kAllAlgorithms),
                       ::testing::Values(gfo::Representation::hhm, gfo::Representation::bhm)),
    [](const auto& param_info) {
      std::string name = std::string(gfo::to_string(std::get<0>(param_info.param))) + "_" +
                         std::string(gfo::to_string(std::get<1>(param_info.param)));
      for (char& ch : name) if (ch == '-') ch = '_';
      return name;
    });

TEST(ReferenceCases, InitialPointMethods_AllFindTheSameOptimum) {
  for (const Case& c : cases()) {
    if (c.expected["hhm"]["status"] != "optimal") continue;
    SCOPED_TRACE(c.name);
    for (const gfo::InitialPointMethod method :
         {gfo::InitialPointMethod::han, gfo::InitialPointMethod::han_blocks, gfo::InitialPointMethod::gradient,
          gfo::InitialPointMethod::dual}) {
      gfo::Formulation formulation(gfo_json::models_of(c.problem), gfo::Representation::hhm);
      ASSERT_TRUE(formulation.update(c.problem.contacts, c.problem.wrench));
      gfo::Workspace workspace(formulation);
      gfo::SolverSettings settings;
      settings.initial_point = method;
      const gfo::SolveResult result = gfo::solve(formulation, settings, workspace);
      ASSERT_EQ(result.status, gfo::SolveStatus::optimal);
      ASSERT_TRUE(result.initial_point_method.has_value());
      const double objective = c.expected["hhm"]["objective"];
      EXPECT_NEAR(result.objective, objective, 1e-9 * std::abs(objective));
    }
  }
}

// The dual start is the dual's optimum in closed form (x_b = 2 J^-1 s_b / r_b per contact): run
// to its tolerance (decrement 1e-6) and moved onto G x = w, its forces are the reference's
// (cvxopt's) optimum before the algorithm takes a step, wherever the dual converges within its
// budget; the Newton steps the algorithm then needs are at most one. Where it does not converge
// (a far-off optimum), auto's ray or Han's phase I decide; such cases are counted, not hidden.
TEST(ReferenceCases, DualStart_IsTheReferenceOptimum_BeforeAnyStep) {
  int converged = 0;
  int optimal_cases = 0;
  for (const Case& c : cases()) {
    if (c.expected["hhm"]["status"] != "optimal") continue;
    ++optimal_cases;
    SCOPED_TRACE(c.name);
    gfo::Formulation formulation(gfo_json::models_of(c.problem), gfo::Representation::hhm);
    ASSERT_TRUE(formulation.update(c.problem.contacts, c.problem.wrench));
    gfo::Workspace workspace(formulation);
    gfo::SolverSettings settings;
    settings.initial_point = gfo::InitialPointMethod::dual;
    settings.max_iterations = 0;  // the initial point alone
    const gfo::SolveResult start = gfo::solve(formulation, settings, workspace);
    if (!gfo::has_forces(start)) continue;
    ASSERT_EQ(start.initial_point_method, gfo::InitialPointMethod::dual);
    ASSERT_LT(start.initial_point_iterations, 20);  // below the budget: the dual converged
    ++converged;
    double scale = 0.0;
    for (std::size_t i = 0; i < c.problem.contacts.size(); ++i) {
      for (const double component : c.expected["hhm"]["contacts"][i]["x"]) scale = std::max(scale, std::abs(double(component)));
    }
    for (std::size_t i = 0; i < c.problem.contacts.size(); ++i) {
      const gfo::ContactBlock& block = formulation.blocks()[i];
      const std::vector<double> xi = c.expected["hhm"]["contacts"][i]["x"];
      for (int j = 0; j < block.force_dim; ++j) {
        EXPECT_NEAR(workspace.forces()(block.x_offset + j), xi[static_cast<std::size_t>(j)], 1e-5 * scale)
            << "contact " << i << " component " << j;
      }
    }
    settings.max_iterations = 200;
    const gfo::SolveResult solved = gfo::solve(formulation, settings, workspace);
    ASSERT_EQ(solved.status, gfo::SolveStatus::optimal);
    EXPECT_LE(solved.iterations, 1);
  }
  // Most reference grasps: every one but those whose optimum lies far out.
  EXPECT_GE(converged, optimal_cases * 3 / 4) << converged << " of " << optimal_cases;
}

// max_initial_iterations bounds the whole initial point (the controller's cycle sets 30): the
// dual start, Han's phase I after it and the cost path share it. On every reference grasp, with
// budgets that cut some of them short.
TEST(ReferenceCases, InitialPointBudget_IsOneBudgetForAllTheMethodsAutoTries) {
  int cut_short = 0;
  for (const Case& c : cases()) {
    for (const gfo::Representation representation : {gfo::Representation::hhm, gfo::Representation::bhm}) {
      gfo::Formulation formulation(gfo_json::models_of(c.problem), representation);
      if (!formulation.update(c.problem.contacts, c.problem.wrench) || !formulation.wrench_in_range()) continue;
      gfo::Workspace workspace(formulation);
      for (const int budget : {3, 8, 30}) {
        SCOPED_TRACE(c.name + " budget " + std::to_string(budget));
        gfo::SolverSettings settings;
        settings.max_initial_iterations = budget;
        const gfo::SolveResult result = gfo::solve(formulation, settings, workspace);
        EXPECT_LE(result.initial_point_iterations, budget);
        cut_short += result.reason == gfo::SolveReason::initial_point_not_found ? 1 : 0;
      }
    }
  }
  EXPECT_GT(cut_short, 0);  // the small budgets do bind on some grasps
}

// The dual start is defined for HHM without force inequalities: asked for elsewhere it is
// refused, with its own reason, before anything runs.
TEST(ReferenceCases, DualStart_BhmOrForceLimits_Refused) {
  const std::vector<Case> all = cases();
  const auto optimal = std::find_if(all.begin(), all.end(), [](const Case& c) { return c.expected["hhm"]["status"] == "optimal"; });
  ASSERT_NE(optimal, all.end());
  const Case& c = *optimal;
  for (const gfo::Representation representation : {gfo::Representation::hhm, gfo::Representation::bhm}) {
    gfo::Formulation formulation(gfo_json::models_of(c.problem), representation);
    ASSERT_TRUE(formulation.update(c.problem.contacts, c.problem.wrench));
    gfo::Workspace workspace(formulation, 0, 4);
    gfo::SolverSettings settings;
    settings.initial_point = gfo::InitialPointMethod::dual;
    settings.algorithm = gfo::Algorithm::interior_point;
    const std::vector<gfo::ForceInequality> limits{gfo::normal_force_limit(0, 1000.0)};
    const bool bhm = representation == gfo::Representation::bhm;
    const gfo::SolveResult result =
        bhm ? gfo::solve(formulation, settings, workspace) : gfo::solve(formulation, settings, workspace, limits);
    EXPECT_EQ(result.status, gfo::SolveStatus::invalid_input);
    EXPECT_EQ(result.reason, gfo::SolveReason::unsupported_initial_point);
  }
}

// Han's phase I decides feasibility with a proof in either form: where the reference (cvxopt)
// says no admissible force exists, the dense and the block-structured barrier both certify it;
// where it says there is one, both find it. In both representations, every reference case.
TEST(ReferenceCases, HanInBlocksAndHanDense_ReachTheReferenceVerdict) {
  int infeasible = 0;
  for (const Case& c : cases()) {
    for (const gfo::Representation representation : {gfo::Representation::hhm, gfo::Representation::bhm}) {
      const std::string rep = representation == gfo::Representation::hhm ? "hhm" : "bhm";
      const std::string expected = c.expected[rep]["status"];
      SCOPED_TRACE(c.name + " " + rep + " expected " + expected);
      gfo::Formulation formulation(gfo_json::models_of(c.problem), representation);
      ASSERT_TRUE(formulation.update(c.problem.contacts, c.problem.wrench));
      if (!formulation.wrench_in_range()) continue;  // decided before any initial point
      gfo::Workspace workspace(formulation);
      for (const gfo::InitialPointMethod method : {gfo::InitialPointMethod::han, gfo::InitialPointMethod::han_blocks}) {
        SCOPED_TRACE(gfo::to_string(method));
        gfo::SolverSettings settings;
        settings.initial_point = method;
        settings.max_iterations = 0;  // the initial point alone
        const gfo::SolveResult result = gfo::solve(formulation, settings, workspace);
        ASSERT_EQ(result.initial_point_method, method);
        if (expected == "infeasible") {
          EXPECT_EQ(result.status, gfo::SolveStatus::infeasible);
          EXPECT_EQ(result.reason, gfo::SolveReason::no_admissible_force);
          infeasible += method == gfo::InitialPointMethod::han_blocks ? 1 : 0;
        } else {
          // Found: then zero iterations, unless the point is already certified optimal.
          EXPECT_TRUE(result.status == gfo::SolveStatus::optimal || result.reason == gfo::SolveReason::iteration_limit)
              << gfo::to_string(result.status) << ": " << gfo::describe(result.reason);
        }
      }
    }
  }
  EXPECT_GT(infeasible, 0);  // the set holds grasps without an admissible force
}

}  // namespace
