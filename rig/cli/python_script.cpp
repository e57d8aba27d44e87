#include "python_script.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#ifndef HANDRIG_PYTHON
#error "HANDRIG_PYTHON must name the Python interpreter"
#endif

namespace handrig::rig_cli {

namespace {

std::filesystem::path script_path(const PythonScript& s) {
  std::vector<std::filesystem::path> tried;
  if (const char* env = std::getenv(s.environment.c_str()); env != nullptr && *env != '\0') tried.emplace_back(env);
  tried.emplace_back(s.source_path);
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) tried.push_back(self.parent_path() / ".." / "share" / "handrig" / s.folder);
  std::string list;
  for (const std::filesystem::path& dir : tried) {
    if (std::filesystem::is_regular_file(dir / s.script)) return dir / s.script;
    list += (list.empty() ? "" : ", ") + dir.string();
  }
  throw std::runtime_error("cannot find " + s.script + " (looked in " + list + "; set " + s.environment + ")");
}

}  // namespace

int run_python_script(const PythonScript& script, const std::vector<std::string>& arguments) {
  std::vector<std::string> words{HANDRIG_PYTHON, script_path(script).string()};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  struct sigaction ignore{};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  struct sigaction old_int{};
  struct sigaction old_quit{};
  ::sigaction(SIGINT, &ignore, &old_int);
  ::sigaction(SIGQUIT, &ignore, &old_quit);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGQUIT, &old_quit, nullptr);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // An ignored SIGINT survives exec, and Python then never raises KeyboardInterrupt.
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGQUIT, &old_quit, nullptr);
    ::execv(HANDRIG_PYTHON, argv.data());
    std::fprintf(stderr, "rig: cannot run %s: %s\n", HANDRIG_PYTHON, std::strerror(errno));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      status = -1;
      break;
    }
  }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGQUIT, &old_quit, nullptr);
  if (status == -1) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace handrig::rig_cli
