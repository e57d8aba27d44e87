#include "handrig/canopen/ids.hpp"

namespace handrig::canopen {

CodecStatus identify_message(const can::Frame& frame, DeviceProfile profile, NodeId node,
                             MessageKind& kind) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  if (frame.extended || frame.remote) return CodecStatus::wrong_format;
  if (frame.id == kNmtCobId) {
    kind = MessageKind::nmt;
    return CodecStatus::ok;
  }
  if (frame.id == kSyncCobId) {
    kind = MessageKind::sync;
    return CodecStatus::ok;
  }
  if (frame.id > 0x7FFU || (frame.id & kNodeIdMask) != node.value) return CodecStatus::wrong_id;

  const auto function = static_cast<FunctionCode>(frame.id & kFunctionCodeMask);
  MessageKind found{};
  switch (function) {
    case FunctionCode::emergency: found = MessageKind::emergency; break;
    case FunctionCode::heartbeat: found = MessageKind::heartbeat; break;
    case FunctionCode::sdo_rx: found = MessageKind::sdo_request; break;
    case FunctionCode::sdo_tx: found = MessageKind::sdo_response; break;
    case FunctionCode::tpdo1:
      switch (profile) {
        case DeviceProfile::joint_controller: found = MessageKind::joint_feedback; break;
        case DeviceProfile::force_torque_sensor: found = MessageKind::force_torque_sample; break;
        case DeviceProfile::tactile_array: found = MessageKind::tactile_scan_frame; break;
      }
      break;
    case FunctionCode::rpdo1:
      switch (profile) {
        case DeviceProfile::joint_controller: found = MessageKind::joint_command; break;
        case DeviceProfile::force_torque_sensor: found = MessageKind::force_torque_command; break;
        case DeviceProfile::tactile_array: return CodecStatus::unknown_id;
      }
      break;
    default: return CodecStatus::unknown_id;
  }
  kind = found;
  return CodecStatus::ok;
}

}  // namespace handrig::canopen
