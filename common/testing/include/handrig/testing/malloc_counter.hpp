#pragma once
// Counts heap allocations at malloc, to prove that a cyclic path allocates nothing after set-up
// (OSQP's tests do the same for osqp_solve). Counting at malloc, not at operator new, also
// catches Eigen (which calls malloc directly) and the C libraries (ODE, SUNDIALS).
//
// Link handrig::malloc_counter into the test executable: it replaces glibc's malloc, calloc,
// realloc, memalign, posix_memalign and aligned_alloc for that process, forwarding to glibc's
// __libc_* entry points. Not for sanitizer builds, whose allocator cannot be replaced.

namespace handrig::testing {

enum class CountedThreads {
  all,          ///< every thread's allocations (a library's helper threads included)
  this_thread,  ///< only the calling thread's (e.g. the cycle, not a writer thread beside it)
};

/// Starts a count from zero.
void start_counting_allocations(CountedThreads threads = CountedThreads::all) noexcept;
/// Stops counting and returns how many allocations were made since the start.
long stop_counting_allocations() noexcept;

}  // namespace handrig::testing
