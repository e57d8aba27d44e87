#pragma once
// The controller's side of a fingertip tactile array: scans reassembled from their 5 frames
// (TactileScanAssembler), only ever whole. A scan still incomplete `period_sync_cycles` cycles
// after its first frame is dropped and counted (its period is over: the next scan is due).
//
// How old a scan is: it is read at SYNC k (frame 4 echoes k's counter, which the reading's stamp
// carries) and completes with frame 4 in cycle k + 4, the one cycle in which it is fresh. It
// stays the newest scan until the next one completes in cycle k + P + 4 (P =
// period_sync_cycles), so the newest scan is 4 to P + 3 cycles old: 4..13 ms at the default
// P = 10 and 1 kHz; sync_age_cycles(reading().stamp.sync_counter) tells the age now. A scan that
// completes later than k + 4 (a frame was delayed) is late (ProxyCounters::late_frames): kept if
// newer than the reading, never fresh.

#include <cstdint>

#include "handrig/canopen/tactile.hpp"
#include "handrig/nodes/device_proxy.hpp"

namespace handrig::nodes {

struct TactileReading {
  /// The last complete scan: raw taxel counts (kTactilePressureKpaPerCount kPa each).
  canopen::TactileScan scan{};
  /// The counter of the SYNC the scan was read at (scan.sync_counter), the receive time of the
  /// frame that completed it; fresh only in the cycle it completed in, if that is the cycle its
  /// frame 4 is due (4 after the scan's SYNC).
  ReadingStamp stamp{};
};

class TactileProxy final : public DeviceProxy {
 public:
  explicit TactileProxy(const ProxyConfig& config, canopen::TactileScanSchedule schedule = {});

  void enable() noexcept { request_operational(true); }

  [[nodiscard]] const TactileReading& reading() const noexcept { return reading_; }
  [[nodiscard]] std::uint64_t scans_completed() const noexcept { return scans_completed_; }
  /// Scans dropped because frames were missing (mixed with the next scan, or expired).
  [[nodiscard]] std::uint64_t scans_incomplete() const noexcept { return scans_incomplete_; }

 protected:
  void on_process_data(const can::Frame& frame, canopen::MessageKind kind,
                       std::chrono::microseconds received_at) noexcept override;
  void on_cycle_begin(std::chrono::microseconds now) noexcept override;
  void on_device_reset() noexcept override;
  /// A frame is owed only in the cycles the scan schedule puts one in, learnt from the frame
  /// indices the array sent: frame i of a scan answers the i-th SYNC after the scan's, and frame
  /// 4 is followed by the next scan's frame 0 at the scan period (docs/protocol.md "The scan
  /// protocol"). Until a frame has been seen, and after a frame owed did not come, none is owed.
  [[nodiscard]] bool data_due() const noexcept override;
  void on_data_missed() noexcept override;

 private:
  /// The scan read at the SYNC with `scan_sync_counter` completes in the cycle its frame 4 is
  /// due (4 after that SYNC).
  [[nodiscard]] bool completed_on_time(std::uint8_t scan_sync_counter) const noexcept;

  canopen::TactileScanSchedule schedule_{};
  canopen::TactileScanAssembler assembler_{};
  TactileReading reading_{};
  bool scan_seen_{false};
  std::uint32_t cycles_since_scan_start_{0};
  std::uint64_t scans_completed_{0};
  std::uint64_t scans_incomplete_{0};
  /// The cycle (cycle_number()) in which the next frame is due; 0: not known.
  std::uint64_t frame_due_cycle_{0};
};

}  // namespace handrig::nodes
