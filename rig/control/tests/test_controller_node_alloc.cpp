// The controller node's cycle allocates nothing after set-up: every heap allocation (new and
// malloc) is counted while the loop, the bus hand and the emulated hand run 2000 lockstep cycles on the
// in-process bus through the grasp, the motion and an F/T sensor going silent (stale readings,
// lost, fault). The counter is handrig::malloc_counter.
#include <gtest/gtest.h>

#include "virtual_bus_rig.hpp"
#include "handrig/rig_control/control_config.hpp"

#include "handrig/testing/malloc_counter.hpp"

namespace handrig::rig_control::testing {
namespace {

TEST(ControllerNodeAllocation, TwoThousandCyclesThroughGraspMotionAndAFault_AllocateNothing) {
  const ResolvedExperiment x = load_experiment(HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml");
  VirtualBusRig hand{x.control, x.emulator};
  for (int c = 0; c < 400; ++c) (void)hand.cycle();  // bring-up and the first grasp
  emulator::FaultSpec silent{};
  silent.device = {.kind = emulator::DeviceKind::force_torque, .finger = 0};
  silent.kind = emulator::FaultKind::silent;
  silent.start_cycle = 1500;  // mid-motion: stale readings, lost, fault
  ASSERT_TRUE(hand.emulator->inject(silent, hand.now));
  handrig::testing::start_counting_allocations();
  for (int c = 0; c < 2000; ++c) (void)hand.cycle();
  const long allocations{handrig::testing::stop_counting_allocations()};
  EXPECT_EQ(hand.record().decision.phase, grasp_controller::Phase::fault);  // every path was taken
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace handrig::rig_control::testing
