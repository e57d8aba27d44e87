#pragma once
// What a run is doing, read from its run directory while it runs: the last whole row of
// signals.csv (simulated time, cycle, each finger's force error) and the controller's last phase
// change in events.jsonl. Reading files, not talking to the processes, lets the same display
// follow a run in this process's children or inside User-Mode Linux (whose writes reach the
// host's files through hostfs as they are made).

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace handrig::rig_run {

struct ProgressState {
  std::string phase{"starting"};
  double time_s{0.0};      ///< the controller's time [s]
  std::uint64_t cycles{0};  ///< rows of signals.csv so far
  double force_error_n{0.0};  ///< max over fingers of ||x_i^d - x_i|| in the last row [N] (NaN: no reading)
};

class RunProgress {
 public:
  explicit RunProgress(std::filesystem::path run_directory);
  /// Reads what is new; returns the state (unchanged where nothing new was written).
  const ProgressState& poll();

 private:
  void read_signals();
  void read_events();
  std::filesystem::path dir_;
  std::vector<std::size_t> desired_{};   ///< column indices, finger-major, x y z
  std::vector<std::size_t> measured_{};
  std::size_t time_column_{0};
  std::size_t cycle_column_{1};
  std::uintmax_t events_offset_{0};
  ProgressState state_{};
};

/// One progress line on a terminal: overwritten in place ("\r" and clear to the end of line).
void show_progress(std::FILE* terminal, const std::string& experiment, const ProgressState& state);
/// Ends the progress line (a newline) if one was shown.
void end_progress(std::FILE* terminal);

}  // namespace handrig::rig_run
