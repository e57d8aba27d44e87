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
  contacts.push_back(handrig::gfo::test_grasps::sphere_contact(0.11, 0.6, 1.0, ContactModel::SoftFinger, 0.6, 0.01));
  std::vector<ContactModel> models;
  for (const Contact& c : contacts) models.push_back(c.model);
  Formulation f(models, representation);
  SolverSettings settings;
  settings.algorithm = algorithm;
  settings.max_iterations = 5000;
  settings.record_history = true;
  Workspace ws(f, 6000);
  ASSERT_TRUE(f.update(contacts, handrig::gfo::test_grasps::paper_wrench()));
  ASSERT_EQ(solve(f, settings, ws).status, SolveStatus::Optimal);
  std::vector<Contact> moved = contacts;
  for (Contact& c : moved) c.position_m += Eigen::Vector3d(0.0, 0.0, 1e-3);
  SolveResult warm;
  const long count = allocations_during([&] {
    (void)f.update(moved, handrig::gfo::test_grasps::paper_wrench());
    warm = solve_warm(f, settings, ws);
  });
  EXPECT_EQ(warm.status, SolveStatus::Optimal);
  EXPECT_TRUE(warm.warm_started);
  EXPECT_EQ(count, 0);
}

TEST_P(NoAllocation, ColdSolve_AllocatesNothing) {
  const auto [algorithm, representation] = GetParam();
  const std::vector<ContactModel> models(3, ContactModel::PointWithFriction);
  Formulation f(models, representation);
  SolverSettings settings;
  settings.algorithm = algorithm;
  settings.max_iterations = 5000;
  Workspace ws(f);
  ASSERT_TRUE(f.update(handrig::gfo::test_grasps::paper_contacts(), handrig::gfo::test_grasps::paper_wrench()));
  ASSERT_EQ(solve(f, settings, ws).status, SolveStatus::Optimal);
  SolveResult cold;
  const long count = allocations_during([&] { cold = solve(f, settings, ws); });
  EXPECT_EQ(cold.status, SolveStatus::Optimal);
  EXPECT_EQ(count, 0);
}

INSTANTIATE_TEST_SUITE_P(
    AllAlgorithms, NoAllocation,
    ::testing::Combine(::testing::ValuesIn(kAllAlgorithms),
                       ::testing::Values(Representation::HHM, Representation::BHM)));

}  // namespace
