#pragma once
// `rig emulate`: the emulated hand as its own process on SocketCAN. Opens the interfaces by
// name, runs the HandEmulator in the configured time mode, reads run-time fault commands from
// a control stream (stdin or a FIFO), writes the events log, and stops cleanly on SIGINT or
// SIGTERM or after a given number of SYNCs.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "handrig/emulator/hand_emulator.hpp"

namespace handrig::rig_emulate {

struct EmulateOptions {
  std::filesystem::path config{};
  /// Overrides the configuration's bus.interfaces when not empty.
  std::vector<std::string> interfaces{};
  /// Overrides the configuration's time.mode when set.
  std::optional<emulator::TimeMode> time_mode{};
  /// Stop after this many SYNCs (emulator cycles); 0 = run until a signal.
  std::uint64_t cycles{0};
  /// The events log (JSON lines); empty = none.
  std::filesystem::path events{};
  /// The plant's truth, one row per SYNC (plant.csv, docs/run-directory.md); empty = none. A
  /// file that must not exist yet.
  std::filesystem::path truth{};
  /// Where run-time fault commands come from: "-" = stdin, a path (a FIFO), or empty = none.
  std::string control{"-"};
};

/// Runs the emulator until stopped. Throws (std::invalid_argument, std::system_error) for set-up
/// errors, naming what is wrong; returns the exit status (0) otherwise.
int run_emulate(const EmulateOptions& options);

}  // namespace handrig::rig_emulate
