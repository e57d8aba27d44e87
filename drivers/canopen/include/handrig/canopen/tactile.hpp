#pragma once
// Process data of a fingertip tactile array: 16 x 16 taxels at 8 bits. One scan (256 bytes) is
// split over 5 CAN FD frames with bit-rate switch, all on TPDO1 (0x180 + node), told apart by the
// frame index in byte 0 (the DBC's multiplexor):
//
//   byte 0      frame index  u8  0..4
//   byte 1      scan counter u8  +1 per scan, wraps 255 -> 0; equal in all frames of a scan
//   frames 0..3: bytes 2..63 = taxels 62*i .. 62*i+61        (length 64)
//   frame 4:     bytes 2..9  = taxels 248..255, bytes 10..11 = status u16,
//                byte 12 = sync counter u8, bytes 13..15 reserved 0          (length 16)
//                status bit 0 taxel fault, bit 1 scan overrun (the previous scan was dropped);
//                sync counter: the counter of the SYNC the scan was sampled at (1..240, 0 for
//                a SYNC without counter). Frame 4 goes out 4 SYNCs after that one, so this is
//                what tells the master how old the scan is; frames 0..3 need no copy of it, the
//                scan counter keeps them apart from other scans.
//
// Taxel k is row k / 16, column k % 16 (row-major; row 0 distal, column 0 on the finger's
// radial side), 1 count = kTactilePressureKpaPerCount. A scan starts on every N-th SYNC
// (N = TactileScanSchedule::period_sync_cycles) and its 5 frames follow that SYNC in index order.

#include <array>
#include <cstddef>
#include <cstdint>

#include "handrig/can/frame.hpp"
#include "handrig/canopen/codec_status.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/sync.hpp"

namespace handrig::canopen {

inline constexpr std::size_t kTactileRows = 16;
inline constexpr std::size_t kTactileColumns = 16;
inline constexpr std::size_t kTaxelsPerScan = kTactileRows * kTactileColumns;
inline constexpr std::size_t kTactileFramesPerScan = 5;
inline constexpr std::size_t kTaxelsPerFullFrame = 62;
inline constexpr std::size_t kTaxelsInLastFrame = kTaxelsPerScan - 4 * kTaxelsPerFullFrame;  // 8
inline constexpr std::uint8_t kTactileFullFrameLength = 64;
inline constexpr std::uint8_t kTactileLastFrameLength = 16;
/// Pressure per taxel count [kPa/count]; 255 counts = 102 kPa.
inline constexpr double kTactilePressureKpaPerCount = 0.4;

struct TactileStatus {
  bool taxel_fault{false};
  bool scan_overrun{false};
  friend constexpr bool operator==(const TactileStatus&, const TactileStatus&) = default;
};

/// One whole scan, as the device samples it and the assembler returns it.
struct TactileScan {
  std::uint8_t scan_counter{0};
  /// Raw taxel counts, row-major (index 16 * row + column); see kTactilePressureKpaPerCount.
  std::array<std::uint8_t, kTaxelsPerScan> taxels{};
  TactileStatus status{};
  /// The counter of the SYNC the scan was sampled at (1..240; 0 if that SYNC had none).
  std::uint8_t sync_counter{0};
};

/// The contents of one decoded frame of a scan.
struct TactileFramePayload {
  std::uint8_t frame_index{0};
  std::uint8_t scan_counter{0};
  /// The frame's taxels, starting at taxel 62 * frame_index; taxel_count of them are valid.
  std::array<std::uint8_t, kTaxelsPerFullFrame> taxels{};
  std::uint8_t taxel_count{0};
  /// Carried by frame 4 only; all false in frames 0..3.
  TactileStatus status{};
  /// The sampling SYNC's counter; carried by frame 4 only, 0 in frames 0..3.
  std::uint8_t sync_counter{0};
};

/// How often the device scans: every period_sync_cycles-th SYNC (default 10: 100 Hz at 1 kHz).
struct TactileScanSchedule {
  std::uint16_t period_sync_cycles{10};
};

/// Encodes frame `frame_index` (0..4) of a scan; bad_frame_index outside that range,
/// value_out_of_range for frame 4 of a scan whose sync_counter is above 240.
[[nodiscard]] CodecStatus encode_tactile_frame(NodeId node, const TactileScan& scan,
                                               std::size_t frame_index,
                                               can::Frame& frame) noexcept;
/// Decodes one frame; bad_frame_index for an index above 4, wrong_length for a length not
/// matching its index, value_out_of_range for a sync counter above 240 in frame 4.
[[nodiscard]] CodecStatus decode_tactile_frame(const can::Frame& frame, NodeId node,
                                               TactileFramePayload& payload) noexcept;

enum class TactileAssemblyStatus : std::uint8_t {
  frame_accepted,   ///< stored; the scan is not complete yet
  scan_complete,    ///< this frame completed the scan: completed_scan() holds it
  duplicate_frame,  ///< this index was already received for this scan: frame ignored
  mixed_scan,       ///< a frame of another scan counter arrived before the scan was complete:
                    ///< the partial scan is dropped (report names it) and a new one started
  incomplete_scan,  ///< expire(): the period ended with the scan still incomplete; dropped
  bad_frame,        ///< the frame did not decode (report's codec_status says why); ignored
  nothing_pending,  ///< expire() with no partial scan
};

struct TactileAssemblyReport {
  TactileAssemblyStatus status{TactileAssemblyStatus::nothing_pending};
  /// The scan the status is about: the completed scan, or the dropped one (mixed, incomplete).
  std::uint8_t scan_counter{0};
  /// Bit i set: frame i of that scan was missing when it was dropped (mixed, incomplete).
  std::uint8_t missing_frames{0};
  CodecStatus codec_status{CodecStatus::ok};
};

/// Reassembles scans from frames, without allocation. Frames may arrive in any order; a scan is
/// only ever returned whole, never mixed from two scan counters.
class TactileScanAssembler {
 public:
  TactileAssemblyReport add(const TactileFramePayload& payload) noexcept;
  /// Decodes and adds a frame of `node`.
  TactileAssemblyReport add(const can::Frame& frame, NodeId node) noexcept;
  /// Call when the scan period has ended (e.g. on the SYNC that starts the next scan): drops an
  /// incomplete scan and says which frames it lacked.
  TactileAssemblyReport expire() noexcept;

  /// The last completed scan; valid after add() reported scan_complete.
  [[nodiscard]] const TactileScan& completed_scan() const noexcept { return completed_; }
  [[nodiscard]] bool scan_in_progress() const noexcept { return received_frames_ != 0; }

 private:
  void start(std::uint8_t scan_counter) noexcept;

  TactileScan partial_{};
  TactileScan completed_{};
  std::uint8_t received_frames_{0};  // bit i: frame i of partial_ received
};

inline constexpr std::uint8_t kAllTactileFrames = (1U << kTactileFramesPerScan) - 1U;

}  // namespace handrig::canopen
