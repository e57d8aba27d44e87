#pragma once
// The faults the emulated hand can be told to have (docs/emulator.md "Faults"), as plain data: a
// FaultSpec names a device, a kind, when it starts and how long it lasts, and the kind's
// parameters. The same struct comes from the YAML configuration (rig/emulate), from a run-time
// command line (parse_fault_command) and from tests.
//
// Two layers apply them: frame-level kinds (silent, late, drop, duplicate, corrupt, babble) act
// on the frames the device sends (FaultChannel); hardware-level kinds (emcy, stuck, saturate,
// bias, stop_following) act in the plant bindings, so the device node itself reacts to them as it
// would to real electronics (EMCY, sensor fault bits, the following error window).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace handrig::emulator {

enum class DeviceKind : std::uint8_t { joint_controller, force_torque, tactile };

/// One of the 9 devices: kind and finger (0..2). Named "joint0".."joint2", "ft0".."ft2",
/// "tactile0".."tactile2" in configurations, commands and logs.
struct DeviceRef {
  DeviceKind kind{DeviceKind::joint_controller};
  std::uint8_t finger{0};
  friend constexpr bool operator==(DeviceRef, DeviceRef) = default;
};

enum class FaultKind : std::uint8_t {
  // ---- frame level (FaultChannel) -----------------------------------------------------------
  silent,     ///< the device sends nothing (heartbeat loss)
  late,       ///< every frame it sends goes out `late_cycles` SYNCs later
  drop,       ///< each frame it sends is lost with probability `fraction`
  duplicate,  ///< each frame it sends goes out twice with probability `fraction`
  corrupt,    ///< each frame it sends is corrupted (`corrupt_mode`) with probability `fraction`
  babble,     ///< babbling idiot: `babble_frames_per_cycle` garbage frames at `babble_id` per SYNC
  // ---- hardware level (plant bindings) ------------------------------------------------------
  emcy,            ///< the electronics report a fault (`emcy_code`, 0 = the device's usual one)
  stuck,           ///< sensor stuck: at `values` if `values_given`, else at its reading at the start
  saturate,        ///< sensor saturated: the converter clips (`axis`, -1 = all)
  bias,            ///< sensor biased: `values` added (F/T: Fx..Tz [N, N*m]; tactile: values[0] counts)
  stop_following,  ///< joint `joint` of the finger stops following its set-point (held where it is)
};

enum class CorruptMode : std::uint8_t {
  length,   ///< the length becomes another valid length for the frame's kind (wrong DLC)
  payload,  ///< every payload byte becomes pseudo-random garbage
};

/// Largest number of scheduled and active faults an emulator holds (sized at set-up).
inline constexpr std::size_t kMaxFaults = 64;

struct FaultSpec {
  DeviceRef device{};
  FaultKind kind{FaultKind::silent};
  /// The emulator cycle (SYNCs handled, counted from 1) at which it starts; 0 = at the next SYNC.
  std::uint64_t start_cycle{0};
  /// How many cycles it lasts; 0 = until cleared.
  std::uint64_t duration_cycles{0};

  std::uint32_t late_cycles{1};             ///< late: delay in SYNC cycles (>= 1)
  double fraction{1.0};                     ///< drop, duplicate, corrupt: probability per frame, 0..1
  CorruptMode corrupt_mode{CorruptMode::length};
  std::uint32_t babble_id{0x050};           ///< babble: 11-bit id, below every device's frames
  std::uint32_t babble_frames_per_cycle{8}; ///< babble: frames per SYNC (<= kMaxBabbleFramesPerCycle)
  std::uint16_t emcy_code{0};               ///< emcy: 0 = the device's usual fault code
  /// stuck (if values_given), bias: F/T Fx, Fy, Fz [N], Tx, Ty, Tz [N*m]; tactile: values[0] in
  /// bus counts (0.4 kPa each).
  std::array<double, 6> values{};
  bool values_given{false};
  int axis{-1};   ///< saturate / stuck of the F/T sensor: 0..5 = Fx..Tz, -1 = all axes
  int joint{0};   ///< stop_following: 0..5
};

inline constexpr std::uint32_t kMaxBabbleFramesPerCycle = 1000;

[[nodiscard]] constexpr bool is_frame_level(FaultKind kind) noexcept {
  return kind == FaultKind::silent || kind == FaultKind::late || kind == FaultKind::drop ||
         kind == FaultKind::duplicate || kind == FaultKind::corrupt || kind == FaultKind::babble;
}

[[nodiscard]] std::string_view to_string(FaultKind kind) noexcept;
[[nodiscard]] std::string_view to_string(CorruptMode mode) noexcept;
/// "joint0", "ft2", "tactile1".
[[nodiscard]] std::string_view device_name(DeviceRef device) noexcept;
/// Parses a name as device_name() writes it; false if it is none.
[[nodiscard]] bool parse_device(std::string_view name, DeviceRef& out) noexcept;
[[nodiscard]] bool parse_fault_kind(std::string_view name, FaultKind& out) noexcept;
[[nodiscard]] bool parse_corrupt_mode(std::string_view name, CorruptMode& out) noexcept;
/// Checks the parameters of a spec; returns nullptr if it is valid, else what is wrong (a static
/// string naming the parameter).
[[nodiscard]] const char* validate(const FaultSpec& spec) noexcept;

// ---- Run-time commands -------------------------------------------------------------------------
// One command a line (stdin or a FIFO, see rig emulate):
//   fault DEVICE KIND [key=value ...]     start a fault at the next SYNC
//   clear DEVICE [KIND]                   end the device's faults (of that kind, or all)
//   clear all                             end every fault
// keys: for=CYCLES  at=CYCLE  cycles=N (late)  fraction=P  mode=length|payload  id=0x050
//       rate=FRAMES_PER_SYNC  code=0xFF10  axis=N  joint=N  value=V (tactile)
//       fx= fy= fz= tx= ty= tz= (F/T, N and N*m)
// Parsing allocates nothing and never throws: it runs in the emulator's loop.

enum class CommandKind : std::uint8_t { none, fault, clear_device, clear_all };

struct FaultCommand {
  CommandKind kind{CommandKind::none};
  FaultSpec spec{};        ///< fault: the fault; clear_device: the device (and kind if has_kind)
  bool has_kind{false};
};

struct CommandParseResult {
  bool ok{false};
  /// What is wrong (a static string), and the offending word of the line (a view into it).
  const char* error{""};
  std::string_view word{};
};

/// Parses one command line (without its newline). An empty line or a '#' comment is ok with
/// CommandKind::none.
CommandParseResult parse_fault_command(std::string_view line, FaultCommand& out) noexcept;

}  // namespace handrig::emulator
