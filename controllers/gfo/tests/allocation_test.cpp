// "No heap allocation inside a warm solve once the workspace is set up": counted, not assumed.
// Counted at malloc (handrig::malloc_counter), which Eigen calls directly.
#include "handrig/gfo/solver.hpp"
#include "test_problems.hpp"

#include <gtest/gtest.h>

#include "handrig/testing/malloc_counter.hpp"

namespace {

using namespace handrig::gfo;

long allocations_during(auto&& work) {
  handrig::testing::start_counting_allocations();
  work();
  const long allocations{handrig::testing::stop_counting_allocations()};
  return allocations;
}

class NoAllocation : public ::testing::TestWithParam<std::tuple<Algorithm, Representation>> {};

TEST_P(NoAllocation, UpdateAndWarmSolve_AllocateNothing) {
  const auto [algorithm, representation] = GetParam();
  std::vector<Contact> contacts = handrig::gfo::test_grasps::paper_contacts();
  contacts.push_back(handrig::gfo::test_grasps::sphere_contact(0.11, 0.6, 1.0, ContactModel::soft_finger, 0.6, 0.01));
  std::vector<ContactModel> models;
  for (const Contact& c : contacts) models.push_back(c.model);
  Formulation f(models, representation);
  SolverSettings settings;
  settings.algorithm = algorithm;
  settings.max_iterations = 5000;
  settings.record_history = true;
  Workspace ws(f, 6000);
  ASSERT_TRUE(f.update(contacts, handrig::gfo::test_grasps::paper_wrench()));
  ASSERT_EQ(solve(f, settings, ws).status, SolveStatus::optimal);
  std::vector<Contact> moved = contacts;
  for (Contact& c : moved) c.position_m += Eigen::Vector3d(0.0, 0.0, 1e-3);
  SolveResult warm;
  const long count = allocations_during([&] {
    (void)f.update(moved, handrig::gfo::test_grasps::paper_wrench());
    warm = solve_warm(f, settings, ws);
  });
  EXPECT_EQ(warm.status, SolveStatus::optimal);
  EXPECT_TRUE(warm.warm_started);
  EXPECT_EQ(count, 0);
}

TEST_P(NoAllocation, ColdSolve_AllocatesNothing) {
  const auto [algorithm, representation] = GetParam();
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, representation);
  SolverSettings settings;
  settings.algorithm = algorithm;
  settings.max_iterations = 5000;
  Workspace ws(f);
  ASSERT_TRUE(f.update(handrig::gfo::test_grasps::paper_contacts(), handrig::gfo::test_grasps::paper_wrench()));
  ASSERT_EQ(solve(f, settings, ws).status, SolveStatus::optimal);
  SolveResult cold;
  const long count = allocations_during([&] { cold = solve(f, settings, ws); });
  EXPECT_EQ(cold.status, SolveStatus::optimal);
  EXPECT_EQ(count, 0);
}

// Cold solves of grasps that are not symmetric, where the default initial point takes its other
// branches, and the paper's dense Han on them: nothing allocates, and the initial point is the
// one `auto` is meant to reach there. `auto_ran` is that method per representation.
void expect_cold_solves_allocate_nothing(Algorithm algorithm, Representation representation,
                                         const std::vector<Contact>& contacts, const Wrench& wrench,
                                         InitialPointMethod auto_ran) {
  std::vector<ContactModel> models;
  for (const Contact& c : contacts) models.push_back(c.model);
  Formulation f(models, representation);
  ASSERT_TRUE(f.update(contacts, wrench));
  for (const InitialPointMethod method : {InitialPointMethod::automatic, InitialPointMethod::han}) {
    SCOPED_TRACE(to_string(method));
    SolverSettings settings;
    settings.algorithm = algorithm;
    settings.initial_point = method;
    settings.max_iterations = 5000;
    Workspace ws(f);
    const SolveResult first = solve(f, settings, ws);
    SolveResult cold;
    const long count = allocations_during([&] { cold = solve(f, settings, ws); });
    EXPECT_EQ(cold.status, first.status);
    if (algorithm != Algorithm::dual_newton) {
      EXPECT_EQ(cold.initial_point_method, method == InitialPointMethod::automatic ? auto_ran : InitialPointMethod::han);
      EXPECT_GT(cold.initial_point_iterations, 0);
    }
    EXPECT_EQ(count, 0);
  }
}

std::vector<Contact> point_contacts(const double (&data)[3][7]) {
  std::vector<Contact> contacts(3);
  for (std::size_t i = 0; i < 3; ++i) {
    contacts[i].position_m = Eigen::Vector3d(data[i][0], data[i][1], data[i][2]);
    contacts[i].normal = Eigen::Vector3d(data[i][3], data[i][4], data[i][5]);
    contacts[i].mu = data[i][6];
  }
  return contacts;
}

// ../shared/repro/gfo/gravity-3contacts-...json, whose admissible forces are unbounded: in HHM the
// dual start gets there through its continuation in the wrench; in BHM the centre ray fails (the
// squeeze leaves a cone), Han's phase I in the block structure finds a point far above the
// optimum, and the cost-weight path brings it down.
TEST_P(NoAllocation, ColdSolveOfAnAsymmetricGrasp_AllocatesNothing) {
  const auto [algorithm, representation] = GetParam();
  const double data[3][7] = {
      {0.020291065568611894, 0.0055128673876569615, -0.0008533660753914775, -0.9642238339600753, -0.26196939291659394, 0.04055163619688224, 0.6953589255219852},
      {-0.018979909229221246, 0.0032325238100232288, 0.008494770030458926, 0.9019181759248479, -0.15360832041710523, -0.4036682893602509, 0.1415092897995005},
      {-0.016545516442235616, 0.011832167058772923, -0.005393791871700991, 0.7862367427100709, -0.5622601458207506, 0.2563109690089088, 0.5908164724302701}};
  Wrench wrench = Wrench::Zero();
  wrench(2) = -38.52575089355499;
  expect_cold_solves_allocate_nothing(
      algorithm, representation, point_contacts(data), wrench,
      representation == Representation::hhm ? InitialPointMethod::dual : InitialPointMethod::han_blocks);
}

// Grasp 153 of gfo bench's k = 3 sample (random_user_grasp, seed 20040901): in HHM the dual
// start gives up, the centre ray fails, and Han's phase I in the block structure finds the point.
TEST_P(NoAllocation, ColdSolveWhereTheDualStartGivesUp_AllocatesNothing) {
  const auto [algorithm, representation] = GetParam();
  if (representation != Representation::hhm) GTEST_SKIP() << "the dual start is HHM's";
  const double data[3][7] = {
      {0.053861748538683418, -0.044277906849188656, -0.026758453401508692, -0.74502475386089717, 0.58035726997324266, 0.32882146420772834, 0.8895275552699955},
      {0.031771947231454448, 0.025783037791460975, 0.062477309084148891, -0.41822839116627625, -0.34038579303546657, -0.8421535042509084, 0.94511224224988588},
      {-0.0027341132886333211, 0.061753927999332131, 0.041911965119864357, 0.0097142155584951199, -0.8137460000563923, -0.58113946812129802, 0.41735236008240345}};
  Wrench wrench;
  wrench << 18.618928014933761, -21.831477111552772, 28.764828557389293, -1.1761278695262531,
      -0.05338299669047205, -0.080349792285509911;
  expect_cold_solves_allocate_nothing(algorithm, representation, point_contacts(data), wrench,
                                      InitialPointMethod::han_blocks);
}

// Algorithm 5 with strongly active normal-force limits (its closed-form line search and the
// certificate from the centre's Newton step), cold.
TEST(NoAllocationWithLimits, InteriorPointWithActiveLimits_ColdSolveAllocatesNothing) {
  for (const Representation representation : {Representation::hhm, Representation::bhm}) {
    SCOPED_TRACE(representation == Representation::hhm ? "hhm" : "bhm");
    test_grasps::TwoLimitedPaperGrasp g{representation};
    ASSERT_TRUE(g.f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
    ASSERT_EQ(solve(g.f, g.settings, g.ws, g.limits).status, SolveStatus::optimal);
    SolveResult cold;
    const long count = allocations_during([&] { cold = solve(g.f, g.settings, g.ws, g.limits); });
    EXPECT_EQ(cold.status, SolveStatus::optimal);
    EXPECT_EQ(count, 0);
  }
}

// The warm start from an optimum on two limits (slack 1e-11 N), after the grasp moved 1 mm: the
// path that enters the centre path at a larger t (interior_point.cpp) allocates nothing either.
TEST(NoAllocationWithLimits, InteriorPointWarmFromAnOptimumOnTheLimits_AllocatesNothing) {
  for (const Representation representation : {Representation::hhm, Representation::bhm}) {
    SCOPED_TRACE(representation == Representation::hhm ? "hhm" : "bhm");
    test_grasps::TwoLimitedPaperGrasp g{representation};
    ASSERT_TRUE(g.f.update(test_grasps::paper_contacts(), test_grasps::paper_wrench()));
    ASSERT_EQ(solve(g.f, g.settings, g.ws, g.limits).status, SolveStatus::optimal);
    ASSERT_TRUE(g.f.update(test_grasps::paper_contacts(0.111), test_grasps::paper_wrench()));
    SolveResult warm;
    const long count = allocations_during([&] { warm = solve_warm(g.f, g.settings, g.ws, g.limits); });
    EXPECT_EQ(warm.status, SolveStatus::optimal);
    EXPECT_TRUE(warm.warm_started);
    EXPECT_EQ(count, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllAlgorithms, NoAllocation,
    ::testing::Combine(::testing::ValuesIn(kAllAlgorithms),
                       ::testing::Values(Representation::hhm, Representation::bhm)));

}  // namespace
