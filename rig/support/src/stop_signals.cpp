#include "handrig/rig_support/stop_signals.hpp"

namespace handrig::rig_support {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void handrig_rig_on_stop_signal(int signal_number) { g_stop_signal = signal_number; }

}  // namespace

StopSignals::StopSignals() {
  g_stop_signal = 0;
  struct sigaction action{};
  action.sa_handler = handrig_rig_on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

int stop_signal_received() noexcept { return static_cast<int>(g_stop_signal); }

std::chrono::microseconds steady_now() noexcept {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch());
}

}  // namespace handrig::rig_support
