#pragma once
// What makes a killed bus runner take its run with it. A run on the bus is a tree of processes
// that no single signal reaches: candump, `rig control`, `rig emulate`, or with_can_bus.sh, which
// starts User-Mode Linux, which calls setsid(2) and forks helper processes of its own (they outlive
// a SIGKILL of the UML kernel's main process), and inside it the supervisor. Neither a process
// group nor a session holds them all, and PR_SET_PDEATHSIG reaches direct children only. So:
//
//   - every process of the run is marked: the runner puts a variable with a random name in its
//     environment, which every child and every descendant inherits through fork and exec,
//     whatever process group or session it moves to (none of the run's programs clears its
//     environment; /proc/PID/environ shows the environment a process was started with);
//   - a watchdog, a process forked before the first child, in a session of its own (a Ctrl-C or
//     a kill of the runner's process group does not reach it), holds the read end of a pipe
//     whose only write end is the runner's. When the runner ends, by return, exception or any
//     signal, SIGKILL included, the kernel closes that end and the watchdog reads EOF: it gives
//     the run's processes a grace to stop on their own (the direct children have SIGTERM as
//     parent-death signal; with_can_bus.sh then stops User-Mode Linux and removes what it
//     created), then SIGKILLs every process that carries the mark until none is left, and exits.
//
// The runner itself and the watchdog do not carry the mark (setenv changes the runner's copy of
// its environment, not the one /proc shows), so neither is ever matched; a process of another
// run or another user cannot carry it.

#include <sys/types.h>

#include <chrono>
#include <string>

namespace handrig::rig_run {

class RunWatchdog {
 public:
  /// Marks this process's environment (every child started from now on inherits the mark) and
  /// forks the watchdog. Set-up: throws std::system_error if it cannot.
  RunWatchdog();
  /// A normal end: the watchdog reads EOF, finds (normally) nothing left, and is reaped here;
  /// the mark is taken out of this process's environment.
  ~RunWatchdog();
  RunWatchdog(const RunWatchdog&) = delete;
  RunWatchdog& operator=(const RunWatchdog&) = delete;

  /// The environment variable that marks the run's processes ("HANDRIG_RUN_<hex>").
  [[nodiscard]] const std::string& mark() const noexcept { return mark_; }

  /// How long the run's processes have, once the runner has ended, to stop on their own before
  /// the watchdog SIGKILLs them.
  static constexpr std::chrono::milliseconds kGrace{3000};

 private:
  std::string mark_{};
  std::string needle_{};  ///< "\0" + mark_ + "=": one entry of an environment block
  pid_t pid_{-1};
  int pipe_{-1};          ///< the write end; its closing (by the kernel at the latest) is the signal
};

}  // namespace handrig::rig_run
