#pragma once
// Node ids, COB-IDs (CiA 301 predefined connection set) and the hand's default node layout.
// Lower identifiers win arbitration, so the layout gives the joint controllers the lowest node
// ids: their feedback is what the 1 kHz control law waits for.

#include <cstddef>
#include <cstdint>

#include "handrig/can/frame.hpp"
#include "handrig/canopen/codec_status.hpp"

namespace handrig::canopen {

/// A CANopen node id, valid in 1..127.
struct NodeId {
  std::uint8_t value{0};
  friend constexpr bool operator==(NodeId, NodeId) = default;
};

inline constexpr std::uint8_t kMaxNodeId = 127;

[[nodiscard]] constexpr bool is_valid(NodeId node) noexcept {
  return node.value >= 1 && node.value <= kMaxNodeId;
}

/// The function code: the upper 4 bits of an 11-bit COB-ID (CiA 301 predefined connection set).
enum class FunctionCode : std::uint16_t {
  nmt = 0x000,
  sync = 0x080,       ///< with node id 0; with node id 1..127 it is EMCY
  emergency = 0x080,  ///< + node id
  tpdo1 = 0x180,
  rpdo1 = 0x200,
  tpdo2 = 0x280,
  rpdo2 = 0x300,
  tpdo3 = 0x380,
  rpdo3 = 0x400,
  tpdo4 = 0x480,
  rpdo4 = 0x500,
  sdo_tx = 0x580,
  sdo_rx = 0x600,
  heartbeat = 0x700,  ///< + node id; also the boot-up message
};

inline constexpr std::uint32_t kNmtCobId = 0x000;
inline constexpr std::uint32_t kSyncCobId = 0x080;
inline constexpr std::uint32_t kNodeIdMask = 0x07F;
inline constexpr std::uint32_t kFunctionCodeMask = 0x780;

[[nodiscard]] constexpr std::uint32_t cob_id(FunctionCode function, NodeId node) noexcept {
  return static_cast<std::uint32_t>(function) + node.value;
}

// ---- Default layout of the hand ------------------------------------------------------------
// Finger f (0, 1, 2) has three nodes: joint controller 0x10+f, force/torque sensor 0x20+f,
// tactile array 0x30+f. The rig's controller is the NMT master and SYNC producer, node 0x01.

inline constexpr std::size_t kFingerCount = 3;
inline constexpr NodeId kMasterNode{0x01};

[[nodiscard]] constexpr NodeId joint_controller_node(std::size_t finger) noexcept {
  return NodeId{static_cast<std::uint8_t>(0x10U + finger)};
}
[[nodiscard]] constexpr NodeId force_torque_node(std::size_t finger) noexcept {
  return NodeId{static_cast<std::uint8_t>(0x20U + finger)};
}
[[nodiscard]] constexpr NodeId tactile_node(std::size_t finger) noexcept {
  return NodeId{static_cast<std::uint8_t>(0x30U + finger)};
}

// ---- Which message a frame is, for a given device ------------------------------------------

enum class DeviceProfile : std::uint8_t { joint_controller, force_torque_sensor, tactile_array };

enum class MessageKind : std::uint8_t {
  nmt,
  sync,
  emergency,
  heartbeat,
  joint_command,       ///< RPDO1 of a joint controller
  joint_feedback,      ///< TPDO1 of a joint controller
  force_torque_sample, ///< TPDO1 of a force/torque sensor
  force_torque_command,///< RPDO1 of a force/torque sensor (tare)
  tactile_scan_frame,  ///< TPDO1 of a tactile array (one of the frames of a scan)
  sdo_request,         ///< 0x600 + node: a client's SDO request to the node's server (every profile)
  sdo_response,        ///< 0x580 + node: the node's SDO server answering
};

/// Tells which message of `profile` at `node` a frame is, from its identifier alone (a node's
/// receive loop dispatches on this before calling the decoder). NMT and SYNC belong to every
/// node. Returns wrong_id for another node's frame, unknown_id for an identifier of this node
/// that the profile does not define (e.g. TPDO2 of a joint controller), wrong_format for extended or remote frames, bad_node_id for an invalid node.
[[nodiscard]] CodecStatus identify_message(const can::Frame& frame, DeviceProfile profile,
                                           NodeId node, MessageKind& kind) noexcept;

}  // namespace handrig::canopen
