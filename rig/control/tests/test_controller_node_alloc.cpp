// The controller node's cycle allocates nothing after set-up: every heap allocation (new and
// malloc) is counted while ControllerNode and the emulated hand run 2000 lockstep cycles on the
// in-process bus through the grasp, the motion and an F/T sensor going silent (stale readings,
// lost, fault). The replacement of malloc is the one of plant_models/emulator/tests.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

#include "bus_hand.hpp"
#include "handrig/rig/control_config.hpp"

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

namespace handrig::rig::testing {
namespace {

TEST(ControllerNodeAllocation, TwoThousandCyclesThroughGraspMotionAndAFault_AllocateNothing) {
  const ControlConfig config = load_control_config(HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml");
  BusHand hand{config, emulator_for(config)};
  for (int c = 0; c < 400; ++c) (void)hand.cycle();  // bring-up and the first grasp
  emulator::FaultSpec silent{};
  silent.device = {.kind = emulator::DeviceKind::force_torque, .finger = 0};
  silent.kind = emulator::FaultKind::silent;
  silent.start_cycle = 1500;  // mid-motion: stale readings, lost, fault
  ASSERT_TRUE(hand.emulator->inject(silent, hand.now));
  g_counting = true;
  for (int c = 0; c < 2000; ++c) (void)hand.cycle();
  g_counting = false;
  EXPECT_EQ(hand.node->record().decision.phase, control::Phase::fault);  // every path was taken
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
}  // namespace handrig::rig::testing
