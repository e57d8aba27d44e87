#pragma once
// How the rig's long-running processes (rig emulate, rig control) stop cleanly: SIGINT and
// SIGTERM set a flag, without SA_RESTART, so that a blocked poll() or receive returns at once
// and the loop sees the flag; the previous handlers come back when the guard goes out of scope.

#include <chrono>
#include <csignal>

namespace handrig::rig_support {

class StopSignals {
 public:
  /// Installs the handlers and clears the flag.
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_{};
  struct sigaction old_term_{};
};

/// The signal that asked to stop since the last StopSignals was made, 0 if none.
[[nodiscard]] int stop_signal_received() noexcept;

/// The monotonic clock as the nodes take their time [us].
[[nodiscard]] std::chrono::microseconds steady_now() noexcept;

}  // namespace handrig::rig_support
