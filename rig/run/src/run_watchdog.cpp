#include "run_watchdog.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <random>
#include <system_error>

namespace handrig::rig_run {

namespace {

// Everything the watchdog does after fork() is async-signal-safe - system calls on fixed
// buffers, no allocation, no exceptions - since the runner may have been anywhere when it forked.

/// Whether the environment block read from `fd` holds `needle` ("\0NAME=": the start of a whole
/// entry, so that a longer name or a value that merely contains the text does not match).
bool environment_holds(int fd, const char* needle, std::size_t length) {
  char block[8192];
  block[0] = '\0';  // the first entry has no NUL before it
  std::size_t kept = 1;
  while (true) {
    const ssize_t n = ::read(fd, block + kept, sizeof block - kept);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    const std::size_t have = kept + static_cast<std::size_t>(n);
    if (::memmem(block, have, needle, length) != nullptr) return true;
    // An entry split between two reads: keep the tail that may begin it.
    kept = std::min(have, length - 1);
    std::memmove(block, block + have - kept, kept);
  }
}

/// Sends `signal_number` (0: none, only count) to every process whose environment holds
/// `needle`; returns how many do. A zombie's environment reads empty: it counts as gone.
int signal_marked(const char* needle, std::size_t length, int signal_number) {
  const int proc = ::open("/proc", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (proc < 0) return 0;
  int found = 0;
  alignas(struct dirent64) char entries[8192];
  ssize_t n = 0;
  while ((n = ::getdents64(proc, entries, sizeof entries)) > 0) {
    for (ssize_t at = 0; at < n;) {
      const auto* entry = reinterpret_cast<const struct dirent64*>(entries + at);
      at += entry->d_reclen;
      const char* name = entry->d_name;
      const std::size_t digits = std::strspn(name, "0123456789");
      if (digits == 0 || name[digits] != '\0' || digits > 10) continue;
      pid_t pid = 0;
      for (std::size_t i = 0; i < digits; ++i) pid = 10 * pid + (name[i] - '0');
      char path[24];
      std::memcpy(path, name, digits);
      std::memcpy(path + digits, "/environ", sizeof "/environ");
      const int fd = ::openat(proc, path, O_RDONLY | O_CLOEXEC);
      if (fd < 0) continue;  // ended meanwhile, or another user's
      const bool marked = environment_holds(fd, needle, length);
      ::close(fd);
      if (!marked) continue;
      ++found;
      if (signal_number != 0) ::kill(pid, signal_number);
    }
  }
  ::close(proc);
  return found;
}

double monotonic_s() {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

[[noreturn]] void watch(int read_end, const char* needle, std::size_t length) {
  // Its own session: a Ctrl-C on the runner's terminal, or a kill of the runner's process group,
  // must not take the watchdog along with the runner. Only the runner's end stops it.
  ::setsid();
  struct sigaction ignore{};
  ignore.sa_handler = SIG_IGN;
  for (const int s : {SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGPIPE, SIGTSTP, SIGTTIN, SIGTTOU}) ::sigaction(s, &ignore, nullptr);
  sigset_t none{};
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  // Nothing of the runner's open: its terminal, or its caller's pipes, would otherwise stay open
  // (and a reader of them waiting) until the watchdog ends.
  const int pipe_end = ::fcntl(read_end, F_DUPFD_CLOEXEC, 3);
  if (pipe_end < 0) ::_exit(1);  // no watchdog then (the parent-death signals remain), never a false alarm
  const int null = ::open("/dev/null", O_RDWR | O_CLOEXEC);
  for (int fd = 0; fd < 3; ++fd) ::dup2(null, fd);
  if (pipe_end > 3) ::close_range(3, static_cast<unsigned>(pipe_end) - 1, 0);
  ::close_range(static_cast<unsigned>(pipe_end) + 1, ~0U, 0);

  // Only EOF says that the runner has ended (nothing is ever written).
  char byte = 0;
  ssize_t n = 0;
  while ((n = ::read(pipe_end, &byte, 1)) != 0) {
    if (n < 0 && errno != EINTR) ::_exit(1);
  }
  // The runner has ended. Its direct children have had SIGTERM (their parent-death signal) and are
  // stopping what they started; whatever is still marked after the grace is killed.
  const timespec tick{0, 50'000'000};
  const double grace_end = monotonic_s() + std::chrono::duration<double>(RunWatchdog::kGrace).count();
  while (signal_marked(needle, length, 0) > 0 && monotonic_s() < grace_end) ::nanosleep(&tick, nullptr);
  // SIGKILL until none is left (a process may fork while it is being killed); bounded, so that a
  // process stuck in the kernel does not keep the watchdog forever.
  const double give_up = monotonic_s() + 60.0;
  while (signal_marked(needle, length, SIGKILL) > 0 && monotonic_s() < give_up) ::nanosleep(&tick, nullptr);
  ::_exit(0);
}

}  // namespace

RunWatchdog::RunWatchdog() {
  std::random_device random;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%08x%08x", random(), random());
  mark_ = std::string("HANDRIG_RUN_") + hex;
  needle_ = std::string(1, '\0') + mark_ + "=";
  int fds[2] = {-1, -1};
  // Close-on-exec: no child may hold the write end, or the runner's death would not be seen.
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::system_error{errno, std::generic_category(), "rig run: the watchdog's pipe"};
  pid_ = ::fork();
  if (pid_ == 0) watch(fds[0], needle_.data(), needle_.size());
  const int fork_error = errno;
  ::close(fds[0]);
  if (pid_ < 0) {
    ::close(fds[1]);
    throw std::system_error{fork_error, std::generic_category(), "rig run: cannot fork the watchdog"};
  }
  pipe_ = fds[1];
  // The value says whose mark it is, for someone reading /proc.
  if (::setenv(mark_.c_str(), std::to_string(::getpid()).c_str(), 1) != 0) {
    const int error = errno;
    ::close(pipe_);
    while (::waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
    }
    throw std::system_error{error, std::generic_category(), "rig run: cannot mark the environment"};
  }
}

RunWatchdog::~RunWatchdog() {
  ::unsetenv(mark_.c_str());
  ::close(pipe_);
  while (::waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
  }
}

}  // namespace handrig::rig_run
