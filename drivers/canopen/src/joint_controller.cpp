#include "handrig/canopen/joint_controller.hpp"

#include "handrig/canopen/detail/bytes.hpp"

namespace handrig::canopen {
namespace {

constexpr std::size_t kFeedbackSyncCounterOffset = 3;
constexpr std::size_t kTargetsOffset = 4;
constexpr std::size_t kPositionsOffset = 4;
constexpr std::size_t kVelocitiesOffset = 28;
constexpr std::size_t kFollowingErrorsOffset = 52;

constexpr bool is_command_mode(std::int8_t raw) noexcept {
  return raw == static_cast<std::int8_t>(OperationMode::cyclic_synchronous_position) ||
         raw == static_cast<std::int8_t>(OperationMode::cyclic_synchronous_velocity);
}
constexpr bool is_display_mode(std::int8_t raw) noexcept {
  return raw == static_cast<std::int8_t>(OperationMode::none) || is_command_mode(raw);
}

// The decoder's shared preamble: id, format, length.
CodecStatus check_pdo(const can::Frame& frame, NodeId node, FunctionCode function,
                      std::uint8_t length) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  if (frame.id != cob_id(function, node)) return CodecStatus::wrong_id;
  if (!detail::has_format(frame, true)) return CodecStatus::wrong_format;
  if (frame.len != length) return CodecStatus::wrong_length;
  return CodecStatus::ok;
}

}  // namespace

CodecStatus encode_joint_command(NodeId node, const JointCommand& command,
                                 can::Frame& frame) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  const auto raw_mode = static_cast<std::int8_t>(command.mode);
  if (!is_command_mode(raw_mode)) return CodecStatus::value_out_of_range;
  const bool position_mode = command.mode == OperationMode::cyclic_synchronous_position;
  const auto& targets =
      position_mode ? command.target_position_rad : command.target_velocity_rad_per_s;
  const double counts_per_unit = position_mode ? kPositionCountsPerRad : kVelocityCountsPerRadPerS;
  const std::int32_t limit = position_mode ? kPositionLimitCounts : kVelocityLimitCounts;

  can::Frame out =
      detail::make_frame(cob_id(FunctionCode::rpdo1, node), true, kJointCommandLength);
  detail::put_u16(out.data, 0, command.controlword);
  detail::put_u8(out.data, 2, static_cast<std::uint8_t>(raw_mode));
  for (std::size_t joint = 0; joint < kJointsPerFinger; ++joint) {
    std::int32_t counts = 0;
    if (!detail::to_counts(targets[joint], counts_per_unit, -limit, limit, counts)) {
      return CodecStatus::value_out_of_range;
    }
    detail::put_i32(out.data, kTargetsOffset + 4 * joint, counts);
  }
  frame = out;
  return CodecStatus::ok;
}

CodecStatus decode_joint_command(const can::Frame& frame, NodeId node,
                                 JointCommand& command) noexcept {
  if (const auto status = check_pdo(frame, node, FunctionCode::rpdo1, kJointCommandLength);
      status != CodecStatus::ok) {
    return status;
  }
  const auto raw_mode = static_cast<std::int8_t>(frame.data[2]);
  if (!is_command_mode(raw_mode)) return CodecStatus::value_out_of_range;
  JointCommand decoded{};
  decoded.controlword = detail::get_u16(frame.data, 0);
  decoded.mode = static_cast<OperationMode>(raw_mode);
  const bool position_mode = decoded.mode == OperationMode::cyclic_synchronous_position;
  auto& targets = position_mode ? decoded.target_position_rad : decoded.target_velocity_rad_per_s;
  const double counts_per_unit = position_mode ? kPositionCountsPerRad : kVelocityCountsPerRadPerS;
  const std::int32_t limit = position_mode ? kPositionLimitCounts : kVelocityLimitCounts;
  for (std::size_t joint = 0; joint < kJointsPerFinger; ++joint) {
    const std::int32_t counts = detail::get_i32(frame.data, kTargetsOffset + 4 * joint);
    if (!detail::in_range(counts, -limit, limit)) return CodecStatus::value_out_of_range;
    targets[joint] = detail::from_counts(counts, counts_per_unit);
  }
  command = decoded;
  return CodecStatus::ok;
}

CodecStatus encode_joint_feedback(NodeId node, const JointFeedback& feedback,
                                  can::Frame& frame) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  const auto raw_mode = static_cast<std::int8_t>(feedback.mode_display);
  if (!is_display_mode(raw_mode)) return CodecStatus::value_out_of_range;
  if (feedback.sync_counter > kMaxSyncCounterOverflow) return CodecStatus::value_out_of_range;
  can::Frame out =
      detail::make_frame(cob_id(FunctionCode::tpdo1, node), true, kJointFeedbackLength);
  detail::put_u16(out.data, 0, feedback.statusword);
  detail::put_u8(out.data, 2, static_cast<std::uint8_t>(raw_mode));
  detail::put_u8(out.data, kFeedbackSyncCounterOffset, feedback.sync_counter);
  for (std::size_t joint = 0; joint < kJointsPerFinger; ++joint) {
    std::int32_t position = 0;
    std::int32_t velocity = 0;
    std::int32_t following_error = 0;
    if (!detail::to_counts(feedback.position_rad[joint], kPositionCountsPerRad,
                           -kPositionLimitCounts, kPositionLimitCounts, position) ||
        !detail::to_counts(feedback.velocity_rad_per_s[joint], kVelocityCountsPerRadPerS,
                           -kVelocityLimitCounts, kVelocityLimitCounts, velocity) ||
        !detail::to_counts(feedback.following_error_rad[joint], kFollowingErrorCountsPerRad,
                           -kFollowingErrorLimitCounts, kFollowingErrorLimitCounts,
                           following_error)) {
      return CodecStatus::value_out_of_range;
    }
    detail::put_i32(out.data, kPositionsOffset + 4 * joint, position);
    detail::put_i32(out.data, kVelocitiesOffset + 4 * joint, velocity);
    detail::put_i16(out.data, kFollowingErrorsOffset + 2 * joint,
                    static_cast<std::int16_t>(following_error));
  }
  frame = out;
  return CodecStatus::ok;
}

CodecStatus decode_joint_feedback(const can::Frame& frame, NodeId node,
                                  JointFeedback& feedback) noexcept {
  if (const auto status = check_pdo(frame, node, FunctionCode::tpdo1, kJointFeedbackLength);
      status != CodecStatus::ok) {
    return status;
  }
  const auto raw_mode = static_cast<std::int8_t>(frame.data[2]);
  if (!is_display_mode(raw_mode)) return CodecStatus::value_out_of_range;
  const std::uint8_t sync_counter = frame.data[kFeedbackSyncCounterOffset];
  if (sync_counter > kMaxSyncCounterOverflow) return CodecStatus::value_out_of_range;
  JointFeedback decoded{};
  decoded.statusword = detail::get_u16(frame.data, 0);
  decoded.mode_display = static_cast<OperationMode>(raw_mode);
  decoded.sync_counter = sync_counter;
  for (std::size_t joint = 0; joint < kJointsPerFinger; ++joint) {
    const std::int32_t position = detail::get_i32(frame.data, kPositionsOffset + 4 * joint);
    const std::int32_t velocity = detail::get_i32(frame.data, kVelocitiesOffset + 4 * joint);
    const std::int32_t following_error =
        detail::get_i16(frame.data, kFollowingErrorsOffset + 2 * joint);
    if (!detail::in_range(position, -kPositionLimitCounts, kPositionLimitCounts) ||
        !detail::in_range(velocity, -kVelocityLimitCounts, kVelocityLimitCounts) ||
        !detail::in_range(following_error, -kFollowingErrorLimitCounts,
                          kFollowingErrorLimitCounts)) {
      return CodecStatus::value_out_of_range;
    }
    decoded.position_rad[joint] = detail::from_counts(position, kPositionCountsPerRad);
    decoded.velocity_rad_per_s[joint] = detail::from_counts(velocity, kVelocityCountsPerRadPerS);
    decoded.following_error_rad[joint] =
        detail::from_counts(following_error, kFollowingErrorCountsPerRad);
  }
  feedback = decoded;
  return CodecStatus::ok;
}

}  // namespace handrig::canopen
