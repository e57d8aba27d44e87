#pragma once
// `rig control`: the grasp controller as its own process on SocketCAN (docs/controller.md
// "rig control"). Opens the interfaces, waits for the devices' boot-up, runs the controller
// against the hand on the bus (bus_hand::BusHand) in the rig's one loop
// (rig_loop::ControlLoop) in lockstep (the controller's time is cycles x period; each cycle waits on the bus for its
// TPDOs) or real time (SYNC on the monotonic clock), records signals.csv and events.jsonl through
// rig/record's RunRecorder and summary.json, and stops at the end of the experiment (releasing or
// done, or a fault shown for run_on_after_fault_s), after --cycles, or on SIGINT/SIGTERM, sending
// NMT stop and reset node to every device at the end.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace handrig::rig_control {

struct ControlOptions {
  std::filesystem::path config{};
  /// Overrides the experiment's bus.interfaces when not empty.
  std::vector<std::string> interfaces{};
  /// true: lockstep (the default), false: real time.
  bool lockstep{true};
  /// Stop after this many cycles (SYNCs); 0 = at the end of the experiment.
  std::uint64_t cycles{0};
  /// signals.csv; its directory also gets events.jsonl (RunRecorder writes both). Empty: none.
  std::filesystem::path signals{};
  /// Must be events.jsonl beside `signals` when both are given (checked; empty = that file).
  std::filesystem::path events{};
  /// summary.json: written incomplete at the start, replaced at the end. Empty: none; required
  /// (or already present) in the signals' directory when `signals` is given, which makes that
  /// directory a run directory (docs/run-directory.md).
  std::filesystem::path summary{};
  /// The guard on a lockstep cycle's wait for its TPDOs [ms] (only against hangs).
  int lockstep_wait_ms{2000};
};

/// Runs the controller. Throws (std::invalid_argument, std::system_error, std::runtime_error) for
/// set-up errors, naming what is wrong; returns the exit status: 0 the experiment completed, 1 it
/// ended in fault or without bring-up, 3 stopped by a signal or --cycles before its end.
int run_control(const ControlOptions& options);

}  // namespace handrig::rig_control
