#include "child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>
#include <thread>

namespace handrig::rig_run {

ChildProcess::ChildProcess(std::string name, const std::vector<std::string>& argv,
                           const std::filesystem::path& stdout_file, const std::filesystem::path& stderr_file)
    : name_(std::move(name)) {
  if (argv.empty()) throw std::invalid_argument{name_ + ": no program to start"};
  constexpr int kNewFile = O_WRONLY | O_CREAT | O_EXCL;
  const int out = ::open(stdout_file.c_str(), kNewFile | O_CLOEXEC, 0644);
  if (out < 0) throw std::system_error{errno, std::generic_category(), name_ + ": cannot create " + stdout_file.string()};
  const int err = stderr_file == stdout_file ? ::dup(out) : ::open(stderr_file.c_str(), kNewFile | O_CLOEXEC, 0644);
  // exec's failure comes back through a close-on-exec pipe: nothing arrives if exec succeeded.
  int report[2] = {-1, -1};
  if (err < 0 || ::pipe2(report, O_CLOEXEC) != 0) {
    const int error = errno;
    ::close(out);
    if (err >= 0) ::close(err);
    throw std::system_error{error, std::generic_category(), name_ + ": cannot set up its output"};
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ == 0) {
    // The child: its own process group (a Ctrl-C on the terminal reaches the runner only); SIGTERM
    // if the runner dies; default signal handling; the files. The runner's handlers go first: until
    // exec they would turn the parent-death signal into a flag that nobody reads, and a runner
    // killed in that moment would leave the child running.
    struct sigaction default_action{};
    default_action.sa_handler = SIG_DFL;
    for (int s = 1; s < NSIG; ++s) {
      struct sigaction current{};
      if (::sigaction(s, nullptr, &current) == 0 && current.sa_handler != SIG_IGN && current.sa_handler != SIG_DFL)
        ::sigaction(s, &default_action, nullptr);
    }
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    sigset_t none{};
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    const int null_in = ::open("/dev/null", O_RDONLY);
    if (null_in < 0 || ::dup2(null_in, STDIN_FILENO) < 0 || ::dup2(out, STDOUT_FILENO) < 0 ||
        ::dup2(err, STDERR_FILENO) < 0) {
      const int error = errno;
      (void)!::write(report[1], &error, sizeof error);
      ::_exit(127);
    }
    ::execvp(args[0], args.data());
    const int error = errno;
    (void)!::write(report[1], &error, sizeof error);
    ::_exit(127);
  }
  const int fork_error = errno;
  ::close(out);
  ::close(err);
  ::close(report[1]);
  if (pid_ < 0) {
    ::close(report[0]);
    throw std::system_error{fork_error, std::generic_category(), name_ + ": cannot fork"};
  }
  ::setpgid(pid_, pid_);  // also here: the child may not have run yet when we signal its group
  int exec_error = 0;
  ssize_t got = 0;
  while ((got = ::read(report[0], &exec_error, sizeof exec_error)) < 0 && errno == EINTR) {
  }
  ::close(report[0]);
  if (got == static_cast<ssize_t>(sizeof exec_error)) {
    int raw = 0;
    while (::waitpid(pid_, &raw, 0) < 0 && errno == EINTR) {
    }
    status_ = raw;
    throw std::system_error{exec_error, std::generic_category(), name_ + ": cannot start " + argv[0]};
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) {
    ::kill(-pid_, SIGKILL);
    int raw = 0;
    while (::waitpid(pid_, &raw, 0) < 0 && errno == EINTR) {
    }
  }
}

bool ChildProcess::running() {
  if (status_) return false;
  int raw = 0;
  const pid_t r = ::waitpid(pid_, &raw, WNOHANG);
  if (r == pid_) {
    status_ = raw;
    return false;
  }
  return true;
}

void ChildProcess::signal(int signal_number) const {
  if (pid_ > 0 && !status_) ::kill(-pid_, signal_number);
}

void ChildProcess::stop(int signal_number, std::chrono::milliseconds grace) {
  if (!running()) return;
  signal(signal_number);
  const auto give_up = std::chrono::steady_clock::now() + grace;
  while (running() && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!running()) return;
  signal(SIGKILL);
  int raw = 0;
  while (::waitpid(pid_, &raw, 0) < 0 && errno == EINTR) {
  }
  status_ = raw;
}

int ChildProcess::exit_code() const noexcept {
  if (!status_ || !WIFEXITED(*status_)) return -1;
  return WEXITSTATUS(*status_);
}

std::string ChildProcess::describe() const {
  if (!status_) return "running";
  if (WIFEXITED(*status_)) return "exited with status " + std::to_string(WEXITSTATUS(*status_));
  if (WIFSIGNALED(*status_)) {
    const int s = WTERMSIG(*status_);
    const char* text = ::sigdescr_np(s);
    return "killed by signal " + std::to_string(s) + (text != nullptr ? std::string(" (") + text + ")" : "");
  }
  return "ended (wait status " + std::to_string(*status_) + ")";
}

}  // namespace handrig::rig_run
