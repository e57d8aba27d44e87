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
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(0.111), test_grasps::paper_wrench()));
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

// The cycle's warm start keeps the interior point's force limits. The limit is a share of
// contact 0's unconstrained normal force, so it is active: Phi is strictly convex, its
// constrained optimum lies on the limit. After a 1 mm move the warm solve starts from the last
// forces (strictly inside the limit, by 1e-11 N at 90 %) and ends at the limited cold optimum.
class WarmStartWithLimits : public ::testing::TestWithParam<double> {};

TEST_P(WarmStartWithLimits, InteriorPoint_KeepsTheLimitAndMatchesTheColdSolve) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, Representation::hhm);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
  SolverSettings settings;
  settings.algorithm = Algorithm::interior_point;
  Workspace free_ws(f);
  ASSERT_EQ(solve(f, settings, free_ws).status, SolveStatus::optimal);
  const double limit_n = GetParam() * free_ws.forces()(2);
  const ForceInequality limit = normal_force_limit(0, limit_n);
  const std::span<const ForceInequality> limits(&limit, 1);
  Workspace ws(f, 0, 1);
  ASSERT_EQ(solve(f, settings, ws, limits).status, SolveStatus::optimal);
  EXPECT_NEAR(ws.forces()(2), limit_n, 1e-7 * limit_n);
  ASSERT_TRUE(f.update(test_grasps::paper_contacts(0.111), test_grasps::paper_wrench()));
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

INSTANTIATE_TEST_SUITE_P(Shares, WarmStartWithLimits, ::testing::Values(0.99, 0.90));

// Two contacts on their limits (4.5 N each, the paper's grasp's unconstrained 5.05 N), the grasp
// moved 1 mm: the warm solve starts 1e-11 N inside both limits, where the barrier's curvature
// made the first Newton system singular at t = 1 (docs/gfo.md); it ends at the cold optimum.
TEST(WarmStartWithTwoLimits, InteriorPoint_FromAnOptimumOnBothLimits_MatchesTheColdSolve) {
  for (const Representation representation : {Representation::hhm, Representation::bhm}) {
    SCOPED_TRACE(representation == Representation::hhm ? "hhm" : "bhm");
    test_grasps::TwoLimitedPaperGrasp warm_g{representation};
    ASSERT_TRUE(warm_g.f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
    ASSERT_EQ(solve(warm_g.f, warm_g.settings, warm_g.ws, warm_g.limits).status, SolveStatus::optimal);
    ASSERT_TRUE(warm_g.f.update(test_grasps::paper_contacts(0.111), test_grasps::paper_wrench()));
    test_grasps::TwoLimitedPaperGrasp cold_g{representation};
    ASSERT_TRUE(cold_g.f.update(test_grasps::paper_contacts(0.111), test_grasps::paper_wrench()));
    const SolveResult cold = solve(cold_g.f, cold_g.settings, cold_g.ws, cold_g.limits);
    ASSERT_EQ(cold.status, SolveStatus::optimal);
    const SolveResult warm = solve_warm(warm_g.f, warm_g.settings, warm_g.ws, warm_g.limits);
    ASSERT_EQ(warm.status, SolveStatus::optimal);
    EXPECT_TRUE(warm.warm_started);
    for (const int normal : {2, 5}) EXPECT_NEAR(warm_g.ws.forces()(normal), 4.5, 1e-7 * 4.5) << normal;
    EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * std::abs(cold.objective));
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllAlgorithms, WarmStart,
    ::testing::Combine(::testing::ValuesIn(kAllAlgorithms),
                       ::testing::Values(Representation::hhm, Representation::bhm)));

}  // namespace
