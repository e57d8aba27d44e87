// Counts every heap allocation (C++ new and C malloc, including ODE's and SUNDIALS' own) made
// while the plant steps (handrig::malloc_counter replaces malloc for this process).
#include "handrig/hand_plant/hand_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "handrig/testing/malloc_counter.hpp"

namespace handrig::hand_plant {
namespace {

TEST(HandPlantAllocation, SteppingAGraspAfterSetUp_AllocatesNothing) {
  HandPlant plant{HandPlantConfig{}};
  RigidBodyState object{};
  object.position_m = kinematics::Vec3{0.0, 0.0, 0.56};
  const auto& a{plant.config().geometry.base_angles_rad};
  const auto q0{solve_grasp(plant.model(), object.position_m, 0.122, 0.02,
                            {ContactSite{a[0], 0.0}, ContactSite{a[1], 0.0}, ContactSite{a[2], 0.0}}, 5e-4)};
  plant.reset(object, q0);
  // Warm-up: ODE sizes its step arena and its joint group's block on first use.
  for (int k{0}; k < 10; ++k) plant.step(1e-3, hold(q0));
  handrig::testing::start_counting_allocations();
  for (int k{0}; k < 500; ++k) {
    auto q{q0};
    q[1](1) += 0.002 * std::sin(0.01 * k);
    plant.step(1e-3, hold(q));
  }
  const long allocations{handrig::testing::stop_counting_allocations()};
  EXPECT_EQ(allocations, 0);
}

TEST(HandPlantAllocation, CounterSeesSetUpAllocations) {
  // The hook itself works: set-up (ODE world, CVODE memory, vectors) does allocate.
  handrig::testing::start_counting_allocations();
  { HandPlant plant{HandPlantConfig{}}; }
  const long allocations{handrig::testing::stop_counting_allocations()};
  EXPECT_GT(allocations, 10);
}

}  // namespace
}  // namespace handrig::hand_plant
