#pragma once
// The controller's side of a fingertip force/torque sensor: the wrench with its time stamp,
// the sample counter checked for lost and stale samples, and the tare command.
//
// Fresh is only the sample echoing the current cycle's SYNC counter. A sample echoing an earlier
// SYNC is late (ProxyCounters::late_frames): it updates the values, with its own old stamp and
// fresh = false, only if its sample counter is ahead of the reading's, so a late sample never
// replaces a newer one and the on-time sample of a cycle wins whenever it arrives.

#include <cstdint>

#include "handrig/canopen/force_torque.hpp"
#include "handrig/nodes/device_proxy.hpp"

namespace handrig::nodes {

struct ForceTorqueReading {
  /// Wrench on the fingertip in the sensor frame [N, N*m], sample counter and status.
  canopen::ForceTorqueSample sample{};
  ReadingStamp stamp{};
};

class ForceTorqueProxy final : public DeviceProxy {
 public:
  explicit ForceTorqueProxy(const ProxyConfig& config);

  /// Bring the sensor to operational (NMT start through BusMaster).
  void enable() noexcept { request_operational(true); }
  /// Sent with the next write_commands(); the sensor applies it at the following SYNC.
  void request_tare() noexcept { pending_ = Pending::tare; }
  void request_clear_tare() noexcept { pending_ = Pending::clear; }

  void write_commands(std::chrono::microseconds now, can::Channel& channel) noexcept override;

  [[nodiscard]] const ForceTorqueReading& reading() const noexcept { return reading_; }
  /// The reading answering the current SYNC has come (reading().stamp.fresh).
  [[nodiscard]] bool delivered() const noexcept override { return reading_.stamp.fresh; }
  /// Samples the counter says were never received (gaps between accepted samples).
  [[nodiscard]] std::uint64_t lost_samples() const noexcept { return lost_samples_; }

 protected:
  void on_process_data(const can::Frame& frame, canopen::MessageKind kind,
                       std::chrono::microseconds received_at) noexcept override;
  void on_cycle_begin(std::chrono::microseconds now) noexcept override;
  void on_device_reset() noexcept override;

 private:
  enum class Pending : std::uint8_t { none, tare, clear };

  /// Makes `sample` the reading; `ahead` is its sample counter minus the reading's (mod 2^16).
  void take(const canopen::ForceTorqueSample& sample, std::uint16_t ahead,
            std::chrono::microseconds received_at, bool fresh) noexcept;

  ForceTorqueReading reading_{};
  bool sample_seen_{false};
  bool on_time_this_cycle_{false};  // a sample echoing this cycle's SYNC was taken
  // The order of samples is judged against the last one that echoed its own SYNC: a late frame
  // (perhaps corrupted into a counter far ahead) must not make every genuine sample look old.
  static constexpr int kResyncAfterBehindSamples{3};
  bool on_time_seen_{false};
  std::uint16_t last_on_time_counter_{0};
  int behind_streak_{0};  // on-time samples behind the reference, counting up one by one
  std::uint16_t behind_last_{0};
  Pending pending_{Pending::none};
  std::uint64_t lost_samples_{0};
};

}  // namespace handrig::nodes
