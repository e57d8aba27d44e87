// `rig report RUN_DIR [--out DIR]` and `rig compare RUN_A RUN_B [--out FILE]`: thin C++ front
// ends to the scripts in rig/report (matplotlib lives in Debian's /usr/bin/python3). The scripts
// are found at $HANDRIG_REPORT_SCRIPTS if set, else at the source path compiled in by CMake,
// else at ../share/handrig/report next to the executable (an installed layout).
#include "commands.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef HANDRIG_PYTHON
#error "HANDRIG_PYTHON must name the Python interpreter"
#endif
#ifndef HANDRIG_REPORT_SCRIPTS
#error "HANDRIG_REPORT_SCRIPTS must name rig/report"
#endif

namespace handrig::rig_cli {

namespace {

std::filesystem::path scripts_directory(const std::string& script) {
  std::vector<std::filesystem::path> tried;
  if (const char* env = std::getenv("HANDRIG_REPORT_SCRIPTS"); env != nullptr && *env != '\0') {
    tried.emplace_back(env);
  }
  tried.emplace_back(HANDRIG_REPORT_SCRIPTS);
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) tried.push_back(self.parent_path() / ".." / "share" / "handrig" / "report");
  std::string list;
  for (const std::filesystem::path& dir : tried) {
    if (std::filesystem::is_regular_file(dir / script)) return dir;
    list += (list.empty() ? "" : ", ") + dir.string();
  }
  throw std::runtime_error("cannot find " + script + " (looked in " + list + "; set HANDRIG_REPORT_SCRIPTS)");
}

// Runs the interpreter on the script with the arguments (no shell), returns its exit status.
int run_script(const std::string& script, const std::vector<std::string>& arguments) {
  const std::filesystem::path path = scripts_directory(script) / script;
  std::vector<std::string> words{HANDRIG_PYTHON, path.string()};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::execv(HANDRIG_PYTHON, argv.data());
    std::fprintf(stderr, "rig: cannot run %s: %s\n", HANDRIG_PYTHON, std::strerror(errno));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status) == 0 ? 0 : 1;
  return 1;
}

}  // namespace

void add_report_commands(CLI::App& app, int& exit_status) {
  // CLI11 binds options to storage that must outlive parsing; one subcommand per process.
  struct Options {
    std::string run{};
    std::string out{};
    std::string run_a{};
    std::string run_b{};
    std::string compare_out{};
  };
  static Options options;

  CLI::App* report{
      app.add_subcommand("report", "the paper's figures (PNG) and report.md from a run directory")};
  report->add_option("run", options.run, "the run directory")->required();
  report->add_option("--out", options.out, "where to write them (default RUN/report)");
  report->callback([&exit_status] {
    try {
      // What is and is not a run directory (a missing or damaged summary, one killed as it
      // started) is judged in one place, the scripts' runlib.load_summary.
      std::vector<std::string> arguments{options.run};
      if (!options.out.empty()) arguments.insert(arguments.end(), {"--out", options.out});
      exit_status = run_script("report.py", arguments);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "rig report: %s\n", error.what());
      exit_status = 1;
    }
  });

  CLI::App* compare{app.add_subcommand("compare", "two runs' metrics side by side (Markdown on stdout)")};
  compare->add_option("run_a", options.run_a, "the first run directory")->required();
  compare->add_option("run_b", options.run_b, "the second run directory")->required();
  compare->add_option("--out", options.compare_out, "also write the table to this file");
  compare->callback([&exit_status] {
    try {
      std::vector<std::string> arguments{options.run_a, options.run_b};
      if (!options.compare_out.empty()) arguments.insert(arguments.end(), {"--out", options.compare_out});
      exit_status = run_script("compare.py", arguments);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "rig compare: %s\n", error.what());
      exit_status = 1;
    }
  });
}

}  // namespace handrig::rig_cli
