#pragma once
// A fingertip tactile array on the bus: DeviceNode plus the scan schedule of docs/protocol.md:
// a scan is read at every N-th SYNC processed in operational (the first one included) and its
// frame i (0..4) is sent after the i-th SYNC from there, one frame per cycle. Frame 4 carries the
// counter of the SYNC the scan was read at.

#include <cstdint>

#include "handrig/canopen/tactile.hpp"
#include "handrig/nodes/device_node.hpp"

namespace handrig::nodes {

struct TactileNodeConfig {
  NodeConfig node{};
  /// N >= kTactileFramesPerScan, so that the 5 frames of a scan fit its period.
  canopen::TactileScanSchedule schedule{};
};

class TactileNode final : public DeviceNode {
 public:
  /// `hardware` must outlive the node. Throws std::invalid_argument if the period is below 5.
  TactileNode(const TactileNodeConfig& config, TactileHardware& hardware);

  /// The scan period in force (object 0x2200) [SYNCs].
  [[nodiscard]] std::uint16_t scan_period_sync_cycles() const noexcept { return schedule_.period_sync_cycles; }
  /// The scan being sent (valid after the first scan SYNC).
  [[nodiscard]] const canopen::TactileScan& current_scan() const noexcept { return scan_; }

 protected:
  void on_sync(const SyncContext& sync, can::Channel& channel) noexcept override;
  void on_receive_pdo(const can::Frame& frame, canopen::MessageKind kind, std::chrono::microseconds now,
                      can::Channel& channel) noexcept override;
  void on_nmt_state_changed(canopen::NmtState from, canopen::NmtState to, can::Channel& channel) noexcept override;
  void on_reset_application() noexcept override;
  [[nodiscard]] bool read_profile_object(canopen::SdoMultiplexer multiplexer,
                                         std::int64_t& value) const noexcept override;
  [[nodiscard]] std::uint32_t write_profile_object(canopen::SdoMultiplexer multiplexer, std::int64_t value,
                                                   can::Channel& channel) noexcept override;

 private:
  TactileHardware* hardware_{nullptr};
  /// As built: NMT reset node returns to it.
  canopen::TactileScanSchedule initial_schedule_{};
  /// In force (0x2200, writable by SDO in pre-operational).
  canopen::TactileScanSchedule schedule_{};
  /// 0x2201: taxels reading below it are sent as 0 [counts].
  std::uint8_t threshold_{0};
  /// The last frame sent (0x2202..0x2204).
  std::uint8_t last_frame_index_{0};
  bool frame_sent_{false};
  std::uint32_t cycle_in_period_{0};
  canopen::TactileScan scan_{};
  bool scan_started_{false};
  std::uint8_t next_scan_counter_{0};
  std::uint16_t active_hardware_fault_{0};
};

}  // namespace handrig::nodes
