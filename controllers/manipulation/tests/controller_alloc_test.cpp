// Counts every heap allocation (C++ new and C malloc) made while the controller steps
// (handrig::malloc_counter replaces malloc for this process).
#include "handrig/manipulation/controller.hpp"

#include "scenario.hpp"

#include <gtest/gtest.h>

#include "handrig/testing/malloc_counter.hpp"

namespace handrig::manipulation {
namespace {

TEST(ManipulationAllocation, SteppingAfterSetUp_AllocatesNothing) {
  test::Scenario s{};
  s.input.object_reference.twist_body_o(2) = 0.01;
  for (FingerInput& f : s.input.fingers) f.plan.alpha_o_dot = Vec2{0.0, 0.01};
  s.input.fingers[1].tactile.fill(0);  // the geometric fallback too
  for (FingerInput& f : s.input.fingers) f.qd_rad_s = FingerJoints::Constant(0.01);
  for (bool from_fingers : {false, true}) {
    ManipulationConfig cfg{};
    cfg.object_orientation_from_fingers = from_fingers;
    const ManipulationModel m{make_manipulation_model(s.hand, cfg)};
    ManipulationWorkspace ws{make_workspace(m, s.q)};
    CycleOutput out{};
    handrig::testing::start_counting_allocations();
    for (int k{0}; k < 200; ++k) (void)step(m, ws, s.input, out);
    const long allocations{handrig::testing::stop_counting_allocations()};
    EXPECT_EQ(allocations, 0) << "object_orientation_from_fingers " << from_fingers;
    EXPECT_EQ(ws.cycles, 200U);
  }
}

}  // namespace
}  // namespace handrig::manipulation
