#pragma once
// A fingertip force/torque sensor on the bus: DeviceNode plus TPDO1 (the wrench, echoing the
// counter of the SYNC it was sampled at) on every SYNC and the tare command (RPDO1). The tare
// offset lives here, in the node: the published wrench is raw minus offset. A tare is applied at
// the SYNC after it was received, on that SYNC's raw sample, and refused (EMCY 0xFF11, offset
// unchanged) if any axis of that sample is saturated.

#include <array>
#include <cstdint>

#include "handrig/canopen/force_torque.hpp"
#include "handrig/nodes/device_node.hpp"

namespace handrig::nodes {

struct ForceTorqueNodeConfig {
  NodeConfig node{};
};

class ForceTorqueNode final : public DeviceNode {
 public:
  /// `hardware` must outlive the node. Throws std::invalid_argument for a bad configuration.
  ForceTorqueNode(const ForceTorqueNodeConfig& config, ForceTorqueHardware& hardware);

  [[nodiscard]] bool tare_active() const noexcept { return tare_active_; }
  /// The offset subtracted from raw samples: Fx, Fy, Fz [N], Tx, Ty, Tz [N*m].
  [[nodiscard]] const std::array<double, 6>& tare_offset() const noexcept { return offset_; }

 protected:
  void on_sync(const SyncContext& sync, can::Channel& channel) noexcept override;
  void on_receive_pdo(const can::Frame& frame, canopen::MessageKind kind, std::chrono::microseconds now,
                      can::Channel& channel) noexcept override;
  void on_reset_application() noexcept override;
  [[nodiscard]] bool read_profile_object(canopen::SdoMultiplexer multiplexer,
                                         std::int64_t& value) const noexcept override;
  [[nodiscard]] std::uint32_t write_profile_object(canopen::SdoMultiplexer multiplexer, std::int64_t value,
                                                   can::Channel& channel) noexcept override;

 private:
  static constexpr std::size_t kMaxFilterLength = 16;
  enum class PendingTare : std::uint8_t { none, tare, clear };

  ForceTorqueHardware* hardware_{nullptr};
  std::array<double, 6> offset_{};
  bool tare_active_{false};
  PendingTare pending_{PendingTare::none};
  std::uint16_t sample_counter_{0};
  std::uint16_t active_hardware_fault_{0};
  /// The last sample sent (0x2100..0x2102 read it).
  canopen::ForceTorqueSample last_sample_{};
  /// 0x2113: gain per axis applied to the raw reading [1e-6]; 1 000 000 leaves it unchanged.
  std::array<std::int32_t, 6> gain_ppm_{1'000'000, 1'000'000, 1'000'000, 1'000'000, 1'000'000, 1'000'000};
  /// 0x2112: the reading is the mean of the last filter_length_ calibrated samples.
  std::uint8_t filter_length_{1};
  std::array<std::array<double, 6>, kMaxFilterLength> filter_ring_{};
  std::size_t filter_next_{0};
  std::size_t filter_filled_{0};
};

}  // namespace handrig::nodes
