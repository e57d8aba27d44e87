#include "handrig/canopen/force_torque.hpp"

#include "handrig/canopen/detail/bytes.hpp"

namespace handrig::canopen {
namespace {

constexpr std::size_t kCounterOffset = 12;
constexpr std::size_t kStatusOffset = 14;
constexpr std::size_t kSyncCounterOffset = 16;
constexpr std::uint16_t kTareActiveBit = 0x0100;
constexpr std::uint16_t kSensorFaultBit = 0x8000;

std::uint16_t pack_status(const ForceTorqueStatus& status) noexcept {
  std::uint16_t word = 0;
  for (std::size_t axis = 0; axis < status.saturated.size(); ++axis) {
    if (status.saturated[axis]) word = static_cast<std::uint16_t>(word | (1U << axis));
  }
  if (status.tare_active) word |= kTareActiveBit;
  if (status.sensor_fault) word |= kSensorFaultBit;
  return word;
}

ForceTorqueStatus unpack_status(std::uint16_t word) noexcept {
  ForceTorqueStatus status{};
  for (std::size_t axis = 0; axis < status.saturated.size(); ++axis) {
    status.saturated[axis] = (word & (1U << axis)) != 0;
  }
  status.tare_active = (word & kTareActiveBit) != 0;
  status.sensor_fault = (word & kSensorFaultBit) != 0;
  return status;
}

constexpr bool is_command(std::uint8_t raw) noexcept {
  return raw == static_cast<std::uint8_t>(ForceTorqueCommand::tare) ||
         raw == static_cast<std::uint8_t>(ForceTorqueCommand::clear_tare);
}

}  // namespace

CodecStatus encode_force_torque_sample(NodeId node, const ForceTorqueSample& sample,
                                       can::Frame& frame) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  if (sample.sync_counter > kMaxSyncCounterOverflow) return CodecStatus::value_out_of_range;
  can::Frame out =
      detail::make_frame(cob_id(FunctionCode::tpdo1, node), true, kForceTorqueSampleLength);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    std::int32_t force = 0;
    std::int32_t torque = 0;
    if (!detail::to_counts(sample.force_n[axis], kForceCountsPerNewton, -kWrenchLimitCounts,
                           kWrenchLimitCounts, force) ||
        !detail::to_counts(sample.torque_n_m[axis], kTorqueCountsPerNewtonMetre,
                           -kWrenchLimitCounts, kWrenchLimitCounts, torque)) {
      return CodecStatus::value_out_of_range;
    }
    detail::put_i16(out.data, 2 * axis, static_cast<std::int16_t>(force));
    detail::put_i16(out.data, 6 + 2 * axis, static_cast<std::int16_t>(torque));
  }
  detail::put_u16(out.data, kCounterOffset, sample.sample_counter);
  detail::put_u16(out.data, kStatusOffset, pack_status(sample.status));
  detail::put_u8(out.data, kSyncCounterOffset, sample.sync_counter);
  frame = out;
  return CodecStatus::ok;
}

CodecStatus decode_force_torque_sample(const can::Frame& frame, NodeId node,
                                       ForceTorqueSample& sample) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  if (frame.id != cob_id(FunctionCode::tpdo1, node)) return CodecStatus::wrong_id;
  if (!detail::has_format(frame, true)) return CodecStatus::wrong_format;
  if (frame.len != kForceTorqueSampleLength) return CodecStatus::wrong_length;
  const std::uint8_t sync_counter = frame.data[kSyncCounterOffset];
  if (sync_counter > kMaxSyncCounterOverflow) return CodecStatus::value_out_of_range;
  ForceTorqueSample decoded{};
  decoded.sync_counter = sync_counter;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const std::int32_t force = detail::get_i16(frame.data, 2 * axis);
    const std::int32_t torque = detail::get_i16(frame.data, 6 + 2 * axis);
    if (!detail::in_range(force, -kWrenchLimitCounts, kWrenchLimitCounts) ||
        !detail::in_range(torque, -kWrenchLimitCounts, kWrenchLimitCounts)) {
      return CodecStatus::value_out_of_range;
    }
    decoded.force_n[axis] = detail::from_counts(force, kForceCountsPerNewton);
    decoded.torque_n_m[axis] = detail::from_counts(torque, kTorqueCountsPerNewtonMetre);
  }
  decoded.sample_counter = detail::get_u16(frame.data, kCounterOffset);
  decoded.status = unpack_status(detail::get_u16(frame.data, kStatusOffset));
  sample = decoded;
  return CodecStatus::ok;
}

CodecStatus encode_force_torque_command(NodeId node, ForceTorqueCommand command,
                                        can::Frame& frame) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  if (!is_command(static_cast<std::uint8_t>(command))) return CodecStatus::value_out_of_range;
  can::Frame out =
      detail::make_frame(cob_id(FunctionCode::rpdo1, node), false, kForceTorqueCommandLength);
  detail::put_u8(out.data, 0, static_cast<std::uint8_t>(command));
  frame = out;
  return CodecStatus::ok;
}

CodecStatus decode_force_torque_command(const can::Frame& frame, NodeId node,
                                        ForceTorqueCommand& command) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  if (frame.id != cob_id(FunctionCode::rpdo1, node)) return CodecStatus::wrong_id;
  if (!detail::has_format(frame, false)) return CodecStatus::wrong_format;
  if (frame.len != kForceTorqueCommandLength) return CodecStatus::wrong_length;
  if (!is_command(frame.data[0])) return CodecStatus::value_out_of_range;
  command = static_cast<ForceTorqueCommand>(frame.data[0]);
  return CodecStatus::ok;
}

}  // namespace handrig::canopen
