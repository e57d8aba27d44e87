#pragma once
// Process data of a joint controller (one per finger, 6 joints, CiA 402 flavoured), exchanged on
// every SYNC. Both PDOs are CAN FD frames with bit-rate switch.
//
//   RPDO1 (0x200 + node, master -> drive), 32 bytes: JointCommand
//     0..1  controlword      u16
//     2     mode of operation i8  (8 = CSP, 9 = CSV)
//     3     reserved, 0
//     4..27 6 x target        i32  CSP: position, 1 urad/count; CSV: velocity, 1 urad/s per count
//     28..31 reserved, 0
//   TPDO1 (0x180 + node, drive -> master), 64 bytes: JointFeedback
//     0..1  statusword       u16
//     2     mode display      i8  (0 = none yet, 8, 9)
//     3     sync counter      u8  the counter of the SYNC the feedback was sampled at (1..240,
//                                 0 for a SYNC without counter)
//     4..27  6 x actual position   i32  1 urad/count
//     28..51 6 x actual velocity   i32  1 urad/s per count
//     52..63 6 x following error   i16  10 urad/count
// Joint angles are the joint's own coordinate (zero and sign as in the finger's kinematic
// model), joint index 0 the most proximal. Reserved bytes are written 0 and ignored on decode, so
// a later revision may use them without breaking older readers.

#include <array>
#include <cstddef>
#include <cstdint>

#include "handrig/can/frame.hpp"
#include "handrig/canopen/codec_status.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/sync.hpp"

namespace handrig::canopen {

inline constexpr std::size_t kJointsPerFinger = 6;

/// Modes of operation (CiA 402 object 0x6060 values).
enum class OperationMode : std::int8_t {
  none = 0,  ///< mode display only: no mode selected yet
  cyclic_synchronous_position = 8,
  cyclic_synchronous_velocity = 9,
};

// Scalings and ranges. Values outside a range are refused by encoder and decoder alike.
inline constexpr double kPositionCountsPerRad = 1e6;          ///< 1 urad per count
inline constexpr std::int32_t kPositionLimitCounts = 10'000'000;  ///< +-10 rad
inline constexpr double kVelocityCountsPerRadPerS = 1e6;      ///< 1 urad/s per count
inline constexpr std::int32_t kVelocityLimitCounts = 20'000'000;  ///< +-20 rad/s
inline constexpr double kFollowingErrorCountsPerRad = 1e5;    ///< 10 urad per count
inline constexpr std::int32_t kFollowingErrorLimitCounts = 32'767;  ///< +-0.32767 rad

inline constexpr std::uint8_t kJointCommandLength = 32;
inline constexpr std::uint8_t kJointFeedbackLength = 64;

/// RPDO1: what the master commands for the coming cycle.
struct JointCommand {
  std::uint16_t controlword{0};
  OperationMode mode{OperationMode::cyclic_synchronous_position};
  /// Target joint positions [rad], |q| <= 10 rad; sent (and decoded) in CSP only.
  std::array<double, kJointsPerFinger> target_position_rad{};
  /// Target joint velocities [rad/s], |qd| <= 20 rad/s; sent (and decoded) in CSV only.
  std::array<double, kJointsPerFinger> target_velocity_rad_per_s{};
};

/// TPDO1: the drive's state sampled at the SYNC.
struct JointFeedback {
  std::uint16_t statusword{0};
  OperationMode mode_display{OperationMode::none};
  /// Echo of the SYNC this feedback was sampled at: its CiA 301 counter (1..240), 0 if that SYNC
  /// had no counter. Lets the master tell a late frame from the answer to the current SYNC.
  std::uint8_t sync_counter{0};
  /// Actual joint positions [rad], |q| <= 10 rad.
  std::array<double, kJointsPerFinger> position_rad{};
  /// Actual joint velocities [rad/s], |qd| <= 20 rad/s.
  std::array<double, kJointsPerFinger> velocity_rad_per_s{};
  /// Position following error, demand minus actual [rad], |e| <= 0.32767 rad (a drive faults
  /// with emcy_code::following_error long before: its window is far smaller).
  std::array<double, kJointsPerFinger> following_error_rad{};
};

/// Encodes RPDO1 for `node`. value_out_of_range for a mode other than CSP/CSV, or a target of
/// the active mode outside its range or not finite (the other mode's array is not looked at).
[[nodiscard]] CodecStatus encode_joint_command(NodeId node, const JointCommand& command,
                                               can::Frame& frame) noexcept;
/// Decodes RPDO1 addressed to `node`. The array of the inactive mode is returned zero.
[[nodiscard]] CodecStatus decode_joint_command(const can::Frame& frame, NodeId node,
                                               JointCommand& command) noexcept;

/// value_out_of_range also for a sync_counter above 240 (no SYNC carries one).
[[nodiscard]] CodecStatus encode_joint_feedback(NodeId node, const JointFeedback& feedback,
                                                can::Frame& frame) noexcept;
[[nodiscard]] CodecStatus decode_joint_feedback(const can::Frame& frame, NodeId node,
                                                JointFeedback& feedback) noexcept;

}  // namespace handrig::canopen
