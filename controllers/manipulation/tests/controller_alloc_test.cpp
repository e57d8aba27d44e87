// Counts every heap allocation (C++ new and C malloc) made while the controller steps, as
// plant_models/hand's allocation test does: malloc and friends forward to glibc's __libc_* entry
// points and count while `g_counting` is set.
#include "handrig/manipulation/controller.hpp"

#include "scenario.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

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

namespace handrig::manip {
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
    g_allocations = 0;
    g_counting = true;
    for (int k{0}; k < 200; ++k) (void)step(m, ws, s.input, out);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "object_orientation_from_fingers " << from_fingers;
    EXPECT_EQ(ws.cycles, 200U);
  }
}

}  // namespace
}  // namespace handrig::manip
