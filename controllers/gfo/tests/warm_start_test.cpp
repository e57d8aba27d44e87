// Warm start for time-varying grasps: after the contacts move 1 mm, the previous forces
// (projected onto the new constraints) start the solve and it ends at the cold solve's optimum.
#include "handrig/gfo/solver.hpp"
#include "test_problems.hpp"

#include <gtest/gtest.h>

namespace {

using namespace handrig::gfo;

class WarmStart : public ::testing::TestWithParam<std::tuple<Algorithm, Representation>> {};

TEST_P(WarmStart, AfterOneMillimetreMove_MatchesColdSolveWithNoMoreIterations) {
  const auto [algorithm, representation] = GetParam();
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, representation);
  SolverSettings settings;
  settings.algorithm = algorithm;
  settings.max_iterations = 5000;
  // The paper's initial point: the default centre ray lies on the symmetric squeeze that holds
  // this grasp's optimum, so a cold solve from it needs no iteration that a warm one could save.
  settings.initial_point = InitialPointMethod::gradient;
  Workspace ws(f);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  ASSERT_EQ(solve(f, settings, ws).status, SolveStatus::optimal);
  // Each contact slides 1 mm along the equator: R dv = 1e-3 m. (At v = 0 this also turns the
  // contact frame by 90 degrees: the tangent rule switches from y to z.)
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(0.110, 1e-3 / 0.110), test_grasps::paper_wrench()));
  Workspace cold_ws(f);
  const SolveResult cold = solve(f, settings, cold_ws);
  ASSERT_EQ(cold.status, SolveStatus::optimal);
  const Eigen::VectorXd cold_forces = cold_ws.forces();
  const SolveResult warm = solve_warm(f, settings, ws);
  ASSERT_EQ(warm.status, SolveStatus::optimal);
  EXPECT_TRUE(warm.warm_started);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * std::abs(cold.objective));
  EXPECT_LT((ws.forces() - cold_forces).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_LE(warm.iterations, cold.iterations);
}

TEST_P(WarmStart, InadmissiblePreviousForces_FallBackToAColdStart) {
  const auto [algorithm, representation] = GetParam();
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, representation);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  SolverSettings settings;
  settings.algorithm = algorithm;
  settings.max_iterations = 5000;
  Workspace ws(f);
  const SolveResult cold = solve(f, settings, ws);
  // Pulling forces (negative normal components) are outside every cone.
  const Eigen::VectorXd pulling = -Eigen::VectorXd::Ones(f.force_dim());
  const SolveResult warm = solve_warm(f, settings, ws, pulling);
  ASSERT_EQ(warm.status, SolveStatus::optimal);
  EXPECT_FALSE(warm.warm_started);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * std::abs(cold.objective));
}

// The cycle's warm start keeps the interior point's force limits. The limit is 99 % of contact
// 0's unconstrained normal force, so it is active: Phi is strictly convex, its constrained
// optimum lies on the limit. (At 90 % the interior point ends uncertified, gap 3.3e-8 against
// 1e-9, from every initial point: an open defect, docs/gfo.md.) After a 1 mm move the warm solve starts from the last forces (still
// strictly inside the limit) and ends at the limited cold optimum.
TEST(WarmStartWithLimits, InteriorPoint_KeepsTheLimitAndMatchesTheColdSolve) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  SolverSettings settings;
  settings.algorithm = Algorithm::interior_point;
  Workspace free_ws(f);
  ASSERT_EQ(solve(f, settings, free_ws).status, SolveStatus::optimal);
  const double limit_n = 0.99 * free_ws.forces()(2);
  const ForceInequality limit = normal_force_limit(0, limit_n);
  const std::span<const ForceInequality> limits(&limit, 1);
  Workspace ws(f, 0, 1);
  ASSERT_EQ(solve(f, settings, ws, limits).status, SolveStatus::optimal);
  EXPECT_NEAR(ws.forces()(2), limit_n, 1e-7 * limit_n);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(0.110, 1e-3 / 0.110), test_grasps::paper_wrench()));
  Workspace cold_ws(f, 0, 1);
  const SolveResult cold = solve(f, settings, cold_ws, limits);
  ASSERT_EQ(cold.status, SolveStatus::optimal);
  const SolveResult warm = solve_warm(f, settings, ws, limits);
  ASSERT_EQ(warm.status, SolveStatus::optimal);
  EXPECT_TRUE(warm.warm_started);
  EXPECT_NEAR(ws.forces()(2), limit_n, 1e-7 * limit_n);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * std::abs(cold.objective));
  // Another algorithm cannot take the limits, warm or cold: refused, not ignored.
  settings.algorithm = Algorithm::newton_recursive;
  EXPECT_EQ(solve_warm(f, settings, ws, limits).status, SolveStatus::invalid_input);
}

INSTANTIATE_TEST_SUITE_P(
    AllAlgorithms, WarmStart,
    ::testing::Combine(::testing::ValuesIn(kAllAlgorithms),
                       ::testing::Values(Representation::hhm, Representation::bhm)));

}  // namespace
