// The emulator's cycle allocates nothing after set-up: every heap allocation (C++ new and C
// malloc, ODE's and CVODE's own included) is counted while master, proxies and emulator run 500
// lockstep cycles with faults starting, acting and ending. The replacement of malloc is the one
// of plant_models/hand/tests/hand_plant_alloc_test.cpp; it is kept out of the sanitizer build.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

#include "emulated_hand.hpp"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);
}

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  note();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  note();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note();
  *out = __libc_memalign(alignment, size);
  return *out == nullptr ? 12 : 0;  // ENOMEM
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
void free(void* p) { __libc_free(p); }
}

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
  g_allocations = 0;
  g_counting = true;
  for (int c = 0; c < 500; ++c) {
    if (c == 250) (void)hand.emulator->apply(command, hand.now);
    hand.cycle_holding();
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(hand.emulator->counters().faults_started, 7U);
  EXPECT_EQ(hand.emulator->counters().faults_ended, 7U);
}

TEST(EmulatorAllocation, TheCounterSeesAnAllocation) {
  g_allocations = 0;
  g_counting = true;
  void* p = std::malloc(64);
  g_counting = false;
  std::free(p);
  EXPECT_EQ(g_allocations.load(), 1);
}

}  // namespace
}  // namespace handrig::emulator::testing
