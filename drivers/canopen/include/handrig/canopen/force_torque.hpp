#pragma once
// Process data of a fingertip 6-axis force/torque sensor, sampled on every SYNC.
//
//   TPDO1 (0x180 + node, sensor -> master), CAN FD with BRS, 20 bytes: ForceTorqueSample
//     0..5   Fx, Fy, Fz       i16  1 mN/count        (+-32.767 N)
//     6..11  Tx, Ty, Tz       i16  1e-5 N*m/count    (+-0.32767 N*m)
//     12..13 sample counter   u16  +1 per sample, wraps 65535 -> 0
//     14..15 status           u16  bit 0..5 saturated Fx..Tz, bit 8 tare offset active,
//                                  bit 15 sensor fault; other bits 0
//     16     sync counter     u8   the counter of the SYNC the sample was taken at (1..240,
//                                  0 for a SYNC without counter)
//     17..19 reserved, 0      (20 is the next CAN FD length above 17)
//   RPDO1 (0x200 + node, master -> sensor), classic, 1 byte: ForceTorqueCommand
//     0      command          u8   1 = tare (zero the offset now), 2 = clear tare
// The wrench is the one the object exerts on the fingertip, expressed in the sensor's frame
// (origin at the sensing element's centre, z along the fingertip's outward normal). The count
// 0x8000 (-32768) is reserved and refused: a saturated axis reports +-32767 and its status bit.

#include <array>
#include <cstdint>

#include "handrig/can/frame.hpp"
#include "handrig/canopen/codec_status.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/sync.hpp"

namespace handrig::canopen {

inline constexpr double kForceCountsPerNewton = 1e3;        ///< 1 mN per count
inline constexpr double kTorqueCountsPerNewtonMetre = 1e5;  ///< 1e-5 N*m per count
inline constexpr std::int32_t kWrenchLimitCounts = 32'767;
inline constexpr std::uint8_t kForceTorqueSampleLength = 20;
inline constexpr std::uint8_t kForceTorqueCommandLength = 1;

struct ForceTorqueStatus {
  /// Per axis Fx, Fy, Fz, Tx, Ty, Tz: the reading is clipped at the range limit.
  std::array<bool, 6> saturated{};
  bool tare_active{false};
  bool sensor_fault{false};
  friend constexpr bool operator==(const ForceTorqueStatus&, const ForceTorqueStatus&) = default;
};

struct ForceTorqueSample {
  /// Force on the fingertip [N], sensor frame, |F_i| <= 32.767 N.
  std::array<double, 3> force_n{};
  /// Torque on the fingertip about the sensor origin [N*m], sensor frame, |T_i| <= 0.32767 N*m.
  std::array<double, 3> torque_n_m{};
  std::uint16_t sample_counter{0};
  ForceTorqueStatus status{};
  /// Echo of the SYNC this sample was taken at: its CiA 301 counter (1..240), 0 if that SYNC had
  /// no counter.
  std::uint8_t sync_counter{0};
};

enum class ForceTorqueCommand : std::uint8_t {
  tare = 0x01,
  clear_tare = 0x02,
};

/// value_out_of_range for an axis outside its range or not finite, or a sync_counter above 240.
[[nodiscard]] CodecStatus encode_force_torque_sample(NodeId node, const ForceTorqueSample& sample,
                                                     can::Frame& frame) noexcept;
[[nodiscard]] CodecStatus decode_force_torque_sample(const can::Frame& frame, NodeId node,
                                                     ForceTorqueSample& sample) noexcept;

[[nodiscard]] CodecStatus encode_force_torque_command(NodeId node, ForceTorqueCommand command,
                                                      can::Frame& frame) noexcept;
[[nodiscard]] CodecStatus decode_force_torque_command(const can::Frame& frame, NodeId node,
                                                      ForceTorqueCommand& command) noexcept;

}  // namespace handrig::canopen
