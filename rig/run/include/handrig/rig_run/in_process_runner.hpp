#pragma once
// `rig run EXPERIMENT.yaml --in-process`: a manipulation experiment with the controller and the
// plant in one process (rig_loop::InProcessRun), recorded cycle by cycle into a new run directory
// (docs/run-directory.md): signals.csv (one row per control cycle, rig_loop::fill_sample with the
// plant's true object pose), events.jsonl (the controller's phase changes, the faults injected,
// the fault the controller declared), summary.json (ManipulationSummary's metrics plus the run's:
// `"bus": "in-process (none)"`, the faults injected, how it ended).
//
// Set-up (the grasp, the controller, the plant) is built before the run directory is made, so a
// configuration that cannot run leaves nothing behind; it throws ExperimentError naming the file.
// The loop allocates nothing. Time is simulated (lockstep): when the writer thread falls behind,
// the loop waits for it rather than drop rows, since no deadline is at stake.

#include "handrig/rig_run/manipulation_experiment.hpp"

#include <filesystem>

namespace handrig::rig_run {

struct InProcessResult {
  /// 0: the run was recorded whole (its summary says completed or aborted); 1: the plant failed
  /// or the record lost rows.
  int exit_status{0};
  std::filesystem::path run_directory{};
};

/// Runs `experiment` into a new directory under `out`; prints the directory and a line of
/// metrics to stdout.
InProcessResult run_in_process(const ManipulationExperiment& experiment, const std::filesystem::path& out);

}  // namespace handrig::rig_run
