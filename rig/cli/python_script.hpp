#pragma once
// The subcommands written in Python (rig report, rig compare, rig sweep) run Debian's
// /usr/bin/python3 on a script of the rig's source tree. A script's folder is found at the
// environment variable named for it if set, else at the source path compiled in by CMake, else
// at ../share/handrig/<folder> next to the executable (an installed layout).

#include <string>
#include <vector>

namespace handrig::rig_cli {

struct PythonScript {
  std::string folder{};        ///< "report", "sweep": the folder under rig/ (and share/handrig/)
  std::string source_path{};   ///< that folder in the source tree (compiled in)
  std::string environment{};   ///< the variable that overrides it (HANDRIG_REPORT_SCRIPTS, ...)
  std::string script{};        ///< the file in it
};

/// Runs the interpreter on the script with the arguments (no shell) and returns its exit status
/// (128 + the signal if one ended it). While it runs, Ctrl-C and SIGQUIT go to the script only
/// (it is in the same process group and receives them itself): the rig waits for it to finish
/// what it writes, as system(3) does.
int run_python_script(const PythonScript& script, const std::vector<std::string>& arguments);

}  // namespace handrig::rig_cli
