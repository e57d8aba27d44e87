// The emulator's cycle allocates nothing after set-up: every heap allocation (C++ new and C
// malloc, ODE's and CVODE's own included) is counted while master, proxies and emulator run 500
// lockstep cycles with faults starting, acting and ending. The counter is
// handrig::malloc_counter; it is kept out of the sanitizer build.
#include <gtest/gtest.h>

#include "emulated_hand.hpp"

#include "handrig/testing/malloc_counter.hpp"

namespace handrig::emulator::testing {
namespace {

TEST(EmulatorAllocation, FiveHundredCyclesWithFaults_AllocateNothing) {
  EmulatorConfig config{};
  const DeviceRef ft1{.kind = DeviceKind::force_torque, .finger = 1};
  const DeviceRef j0{.kind = DeviceKind::joint_controller, .finger = 0};
  const DeviceRef t2{.kind = DeviceKind::tactile, .finger = 2};
  config.faults = {
      {.device = ft1, .kind = FaultKind::late, .start_cycle = 50, .duration_cycles = 100, .late_cycles = 2},
      {.device = ft1, .kind = FaultKind::drop, .start_cycle = 200, .duration_cycles = 50, .fraction = 0.3},
      {.device = j0, .kind = FaultKind::babble, .start_cycle = 100, .duration_cycles = 50, .babble_frames_per_cycle = 10},
      {.device = t2, .kind = FaultKind::stuck, .start_cycle = 120, .duration_cycles = 100},
      {.device = ft1, .kind = FaultKind::bias, .start_cycle = 300, .duration_cycles = 50},
      {.device = j0, .kind = FaultKind::corrupt, .start_cycle = 400, .duration_cycles = 20,
       .corrupt_mode = CorruptMode::payload},
  };
  EmulatedHand hand{config};
  hand.events.events.reserve(64);  // the test's event sink stores events; the emulator does not allocate
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  FaultCommand command{};
  ASSERT_TRUE(parse_fault_command("fault ft0 saturate axis=2 for=30", command).ok);
  handrig::testing::start_counting_allocations();
  for (int c = 0; c < 500; ++c) {
    if (c == 250) (void)hand.emulator->apply(command, hand.now);
    hand.cycle_holding();
  }
  const long allocations{handrig::testing::stop_counting_allocations()};
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(hand.emulator->counters().faults_started, 7U);
  EXPECT_EQ(hand.emulator->counters().faults_ended, 7U);
}

TEST(EmulatorAllocation, TheCounterSeesAnAllocation) {
  // Through a volatile pointer, so the compiler cannot elide the malloc/free pair.
  void* volatile p{nullptr};
  handrig::testing::start_counting_allocations();
  p = std::malloc(64);
  const long allocations{handrig::testing::stop_counting_allocations()};
  std::free(p);
  EXPECT_EQ(allocations, 1);
}

}  // namespace
}  // namespace handrig::emulator::testing
