#pragma once
// Shared helpers of the tests that run on a real SocketCAN bus (through with_can_bus.sh).
// Every wait here waits for an event (a frame, a receiver registering, a child exiting) with a
// generous deadline that only guards against a hang: nothing is paced by sleeps.

#include <poll.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "handrig/can/channel.hpp"
#include "handrig/can/interfaces.hpp"

namespace handrig::can::vcan_test {

using namespace std::chrono_literals;

/// Deadline of any single wait on the bus. Under UML a round trip takes ~0.3 ms, so this is a
/// failure guard, not a pace.
inline constexpr std::chrono::nanoseconds kGuard = 10s;

/// The bus interface from with_can_bus.sh, or "" with a test failure saying why.
inline std::string bus_interface(const char* variable = "HANDRIG_VCAN_IFACE") {
  const char* value = std::getenv(variable);
  if (value == nullptr || *value == '\0') {
    ADD_FAILURE() << variable << " is not set: this test needs a real SocketCAN bus; run it with "
                  << "rig/bus/with_can_bus.sh (ctest does), which provides one natively or under "
                  << "User-Mode Linux";
    return {};
  }
  return value;
}

inline Frame classic_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  Frame f{};
  f.id = id;
  f.extended = extended;
  for (std::uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

inline Frame fd_frame(std::uint32_t id, std::uint8_t len, bool brs, std::uint8_t seed = 0) {
  Frame f{};
  f.id = id;
  f.fd = true;
  f.bitrate_switch = brs;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + i * 7U);
  return f;
}

inline bool same_frame(const Frame& a, const Frame& b) {
  if (a.id != b.id || a.extended != b.extended || a.remote != b.remote || a.fd != b.fd ||
      a.bitrate_switch != b.bitrate_switch || a.error_state_indicator != b.error_state_indicator || a.len != b.len) {
    return false;
  }
  if (a.remote) return true;
  for (std::size_t i = 0; i < a.len; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

inline std::string describe(const Frame& f) {
  std::ostringstream s;
  s << std::hex << "id=0x" << f.id << (f.extended ? " ext" : "") << (f.remote ? " rtr" : "") << (f.fd ? " fd" : "")
    << (f.bitrate_switch ? " brs" : "") << std::dec << " len=" << int{f.len};
  return s.str();
}

/// Receives the next data frame (bus events are skipped and counted by the channel).
inline ::testing::AssertionResult receive_frame(Channel& channel, Received& out,
                                                std::chrono::nanoseconds guard = kGuard) {
  for (;;) {
    if (const std::error_code ec = channel.receive(out, guard)) {
      return ::testing::AssertionFailure() << channel.name() << ": no frame within the guard: " << ec.message();
    }
    if (out.kind == Received::Kind::frame) return ::testing::AssertionSuccess();
  }
}

using can::registered_receivers;

/// Waits until `iface` has more than `baseline` receivers, i.e. a process we started has bound its
/// socket and will see the frames we send from now on. Yields between looks: /proc has no poll.
/// Waits until a new receiver shows on `iface`, the readiness signal of child `pid`, for as long
/// as that child lives: a Python interpreter importing python-can under User-Mode Linux on a busy
/// machine may take far longer than any wall-clock guard that would be fair on a fast one. Fails
/// at once when the child has exited without listening (it is left to be reaped by the caller).
inline ::testing::AssertionResult wait_for_receivers(const std::string& iface, int baseline, pid_t pid) {
  while (registered_receivers(iface) <= baseline) {
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid) {
      return ::testing::AssertionFailure() << "process " << pid << " exited before it listened on " << iface;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds{1});  // a poll for readiness, not pacing
  }
  return ::testing::AssertionSuccess();
}

/// Starts `argv` as a child process with stdout to `stdout_path` ("" keeps ours).
inline pid_t spawn(const std::vector<std::string>& argv, const std::string& stdout_path = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!stdout_path.empty()) {
      if (std::freopen(stdout_path.c_str(), "w", stdout) == nullptr) ::_exit(126);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for a child (at most the guard; then kills it) and returns its exit status, -1 if it
/// did not exit normally, -2 if it had to be killed. The wait is on a pidfd, so it sleeps in
/// poll() rather than spinning.
inline int wait_exit_status(pid_t pid, std::chrono::nanoseconds guard = kGuard) {
  const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
  if (pidfd >= 0) {
    pollfd entry{pidfd, POLLIN, 0};
    const int ready = ::poll(&entry, 1, static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(guard).count()));
    ::close(pidfd);
    if (ready == 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      ADD_FAILURE() << "child " << pid << " still running after the guard; killed";
      return -2;
    }
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in{path};
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

/// A per-test scratch file path under TMPDIR (the UML run directory, or /tmp).
inline std::string scratch_path(const std::string& name) {
  const char* tmp = std::getenv("TMPDIR");
  return std::string{tmp != nullptr && *tmp != '\0' ? tmp : "/tmp"} + "/handrig_" + name + "_" +
         std::to_string(::getpid());
}

}  // namespace handrig::can::vcan_test
