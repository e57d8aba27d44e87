#pragma once
// A process the bus runner starts and supervises (rig emulate, rig control, candump, the bus
// script): started in its own process group, so that a Ctrl-C on the terminal reaches the
// runner alone and the runner decides how each child stops, and with SIGTERM as its parent-death
// signal, so that a child is told at once when the runner is killed (what the child started in
// turn is the child's to stop, and the RunWatchdog's once its grace is over); its output goes to a
// file of the run directory. Set-up errors (no such program included) throw std::system_error
// naming it.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace handrig::rig_run {

class ChildProcess {
 public:
  /// Starts argv[0] (a path, or a name looked up in PATH) with stdin from /dev/null, stdout to
  /// `stdout_file` and stderr to `stderr_file` (the same file when equal; both created new).
  /// `name` says what it is in messages ("rig emulate").
  ChildProcess(std::string name, const std::vector<std::string>& argv, const std::filesystem::path& stdout_file,
               const std::filesystem::path& stderr_file);
  ~ChildProcess();  ///< kills (SIGKILL) and reaps a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] pid_t pid() const noexcept { return pid_; }
  /// Reaps the child if it has ended (never blocks); true while it runs.
  bool running();
  /// Sends `signal_number` to the child's process group (a script's children too).
  void signal(int signal_number) const;
  /// Sends `signal_number`, waits up to `grace` for the end, then SIGKILL. Returns at its end.
  void stop(int signal_number, std::chrono::milliseconds grace);
  /// The raw wait status once ended.
  [[nodiscard]] std::optional<int> wait_status() const noexcept { return status_; }
  /// The exit code if it exited, -1 if a signal ended it or it runs.
  [[nodiscard]] int exit_code() const noexcept;
  /// "exited with status 0", "killed by signal 9 (Killed)", "running".
  [[nodiscard]] std::string describe() const;

 private:
  std::string name_;
  pid_t pid_{-1};
  std::optional<int> status_{};
};

}  // namespace handrig::rig_run
