#include "handrig/testing/malloc_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);
}

namespace {

std::atomic<bool> g_counting_all{false};
thread_local bool t_counting_this{false};
std::atomic<long> g_allocations{0};

void note() noexcept {
  if (t_counting_this || g_counting_all.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

namespace handrig::testing {

void start_counting_allocations(CountedThreads threads) noexcept {
  g_allocations = 0;
  if (threads == CountedThreads::all) {
    g_counting_all = true;
  } else {
    t_counting_this = true;
  }
}

long stop_counting_allocations() noexcept {
  g_counting_all = false;
  t_counting_this = false;
  return g_allocations.load();
}

}  // namespace handrig::testing

extern "C" {
void* malloc(std::size_t size) {
  note();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  note();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  note();
  return __libc_realloc(pointer, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note();
  *out = __libc_memalign(alignment, size);
  return *out == nullptr ? ENOMEM : 0;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
void free(void* pointer) { __libc_free(pointer); }
}
