#pragma once
// The events log (events.jsonl): one JSON object per line, for what happens now and then rather
// than every cycle: state changes, faults, EMCY messages, injected faults, the run's milestones.
// Records are fixed-size (text truncated to fit) so the cyclic side can push them into a ring.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace handrig::rig_record {

enum class EventKind : std::uint8_t {
  info,           ///< a milestone of the run (started, finished, an algorithm done)
  state_change,    ///< a node's or the controller's state changed (`text`: "from -> to")
  fault,          ///< something went wrong (a timeout, an infeasible grasp, a bus error)
  emcy,           ///< a CANopen EMCY message (`code`: the error code, `node`: the node id)
  fault_injected,  ///< the experiment injected a fault on purpose
};
std::string_view to_string(EventKind kind);

struct Event {
  /// Time since the start of the run [s] (lockstep time in lockstep runs).
  double time_s{0.0};
  EventKind kind{EventKind::info};
  /// Who: "controller", "finger2", "bus:vcan0", "rig" (truncated to fit).
  std::array<char, 24> source{};
  /// What, in words (truncated to fit).
  std::array<char, 104> text{};
  /// An error or state code (EMCY error code, SDO abort code); 0 when none.
  std::uint32_t code{0};
  /// CANopen node id, or -1 when not about a node.
  std::int16_t node{-1};
};

/// Builds an event, truncating `source` and `text` to fit. Does not allocate.
Event make_event(double time_s, EventKind kind, std::string_view source, std::string_view text,
                 std::uint32_t code = 0, std::int16_t node = -1) noexcept;

/// Longest line format_event() writes (every character escaped as \u00XX, plus the fields).
inline constexpr std::size_t kMaxEventChars = 1024;

/// Writes the event as one JSON line ending in '\n':
///   {"t_s":1.25,"kind":"emcy","source":"finger2","node":12,"code":33072,"text":"..."}
/// Returns the length, or 0 if `out` is too small. Does not allocate.
std::size_t format_event(const Event& event, std::span<char> out) noexcept;

}  // namespace handrig::rig_record
