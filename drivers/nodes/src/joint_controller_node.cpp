#include "handrig/nodes/joint_controller_node.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace handrig::nodes {

using canopen::DriveCommand;
using canopen::DriveEvent;
using canopen::DriveState;
using canopen::NmtState;

namespace {
const JointControllerNodeConfig& validated(const JointControllerNodeConfig& config) {
  if (config.rpdo_timeout_cycles == 0) {
    throw std::invalid_argument{"JointControllerNode: rpdo_timeout_cycles must be at least 1"};
  }
  // Object 0x6065's range: the TPDO's following error field must be able to show the window.
  if (!(config.following_error_window_rad > 0.0) ||
      config.following_error_window_rad > canopen::kFollowingErrorLimitCounts / canopen::kFollowingErrorCountsPerRad) {
    throw std::invalid_argument{"JointControllerNode: following_error_window_rad must be in (0, 0.32767]"};
  }
  if (config.following_error_time_out.count() < 0 || config.following_error_time_out.count() > 0xFFFF) {
    throw std::invalid_argument{"JointControllerNode: following_error_time_out must be 0..65535 ms"};
  }
  return config;
}

std::int64_t counts(double value, double per_unit) noexcept { return std::llround(value * per_unit); }

/// Axis n's CiA 402 objects are at index + 0x800 n (n = 0..5): the axis and the axis-0 index.
bool split_axis(std::uint16_t index, std::size_t& axis, std::uint16_t& base) noexcept {
  if (index < 0x6000) return false;
  axis = (index - 0x6000U) / canopen::object::axis_offset;
  if (axis >= canopen::kJointsPerFinger) return false;
  base = static_cast<std::uint16_t>(index - axis * canopen::object::axis_offset);
  return true;
}
}  // namespace

JointControllerNode::JointControllerNode(const JointControllerNodeConfig& config, JointHardware& hardware)
    : DeviceNode{config.node, canopen::DeviceProfile::joint_controller},
      initial_config_{validated(config)},
      config_{config},
      hardware_{&hardware} {}

void JointControllerNode::transition_to(DriveState next) noexcept {
  const bool was_energised = drive_state_ == DriveState::switched_on ||
                             drive_state_ == DriveState::operation_enabled ||
                             drive_state_ == DriveState::quick_stop_active;
  const bool energised = next == DriveState::switched_on || next == DriveState::operation_enabled ||
                         next == DriveState::quick_stop_active;
  drive_state_ = next;
  if (was_energised != energised) hardware_->set_power_stage(energised);
  if (next == DriveState::quick_stop_active) hardware_->quick_stop();
  if (!canopen::follows_setpoints(next)) cycles_without_rpdo_ = 0;
}

void JointControllerNode::on_nmt_state_changed(NmtState from, NmtState to, can::Channel& /*channel*/) noexcept {
  if (from == NmtState::boot_up) {
    // Initialisation is done when the boot-up message is out (transition 1).
    transition_to(canopen::apply_event(drive_state_, DriveEvent::initialisation_complete).next);
  }
  // Without NMT operational no set-points arrive: a drive that was following them stops.
  if (to != NmtState::operational && canopen::follows_setpoints(drive_state_)) {
    transition_to(DriveState::quick_stop_active);
    transition_to(canopen::apply_event(drive_state_, DriveEvent::quick_stop_complete).next);
  }
  command_pending_ = false;
}

void JointControllerNode::on_reset_application() noexcept {
  transition_to(DriveState::not_ready_to_switch_on);
  active_mode_ = canopen::OperationMode::none;
  previous_controlword_ = 0;
  following_error_latched_ = false;
  following_error_above_ = false;
  hardware_fault_ = {};
  config_ = initial_config_;
  applied_command_ = {};
  received_command_ = {};
}

void JointControllerNode::on_receive_pdo(const can::Frame& frame, canopen::MessageKind /*kind*/,
                                         std::chrono::microseconds /*now*/, can::Channel& channel) noexcept {
  canopen::JointCommand command{};
  const canopen::CodecStatus status = canopen::decode_joint_command(frame, node_id(), command);
  if (status == canopen::CodecStatus::ok) {
    // The latest RPDO of the cycle wins; it is applied at the next SYNC (synchronous RPDO).
    pending_command_ = command;
    received_command_ = command;
    command_pending_ = true;
    return;
  }
  count_malformed();
  if (status == canopen::CodecStatus::wrong_length || status == canopen::CodecStatus::wrong_format) {
    signal_event(canopen::emcy_code::pdo_length_error, {canopen::kEmcyWholeDevice, 0, 0, 0, 0}, channel);
  } else if (status == canopen::CodecStatus::value_out_of_range) {
    signal_event(canopen::emcy_code::setpoint_out_of_range, {canopen::kEmcyWholeDevice, 0, 0, 0, 0}, channel);
  }
}

void JointControllerNode::run_command(DriveCommand command, can::Channel& channel) noexcept {
  if (command == DriveCommand::fault_reset && drive_state_ == DriveState::fault) {
    // Transition 15 only if the cause is gone: a reset of a present fault is refused (the drive
    // stays in fault and the EMCY stays active).
    if (hardware_fault_.active() || !master_heartbeat_alive()) return;
    following_error_latched_ = false;
    clear_all_faults(channel);
  }
  transition_to(canopen::apply_command(drive_state_, command).next);
}

void JointControllerNode::apply_pending_command(can::Channel& channel) noexcept {
  if (!command_pending_) {
    if (!canopen::follows_setpoints(drive_state_)) return;
    // Hold the last set-point; after the timeout, quick stop (transition 11).
    if (++cycles_without_rpdo_ >= config_.rpdo_timeout_cycles) {
      signal_event(canopen::emcy_code::rpdo_timeout, {canopen::kEmcyWholeDevice, 0, 0, 0, 0}, channel);
      transition_to(canopen::apply_command(drive_state_, DriveCommand::quick_stop).next);
    }
    return;
  }
  command_pending_ = false;
  cycles_without_rpdo_ = 0;
  const canopen::JointCommand& command = pending_command_;
  run_command(canopen::decode_controlword(previous_controlword_, command.controlword), channel);
  previous_controlword_ = command.controlword;
  applied_command_.controlword = command.controlword;
  if (!canopen::follows_setpoints(drive_state_)) return;
  applied_command_ = command;
  active_mode_ = command.mode;
  if (command.mode == canopen::OperationMode::cyclic_synchronous_position) {
    hardware_->command_position(command.target_position_rad);
  } else {
    hardware_->command_velocity(command.target_velocity_rad_per_s);
  }
}

void JointControllerNode::detect_fault(const HardwareFault& fault, can::Channel& channel) noexcept {
  if (raise_fault(fault, channel) || drive_state_ != DriveState::fault) {
    const canopen::DriveTransition t = canopen::apply_event(drive_state_, DriveEvent::fault_detected);
    if (t.number != 0) transition_to(t.next);
  }
}

void JointControllerNode::on_sync(const SyncContext& sync, can::Channel& channel) noexcept {
  // States that end by themselves end one cycle after they began (the ramp / the reaction).
  if (drive_state_ == DriveState::quick_stop_active) {
    transition_to(canopen::apply_event(drive_state_, DriveEvent::quick_stop_complete).next);
  } else if (drive_state_ == DriveState::fault_reaction_active) {
    transition_to(canopen::apply_event(drive_state_, DriveEvent::fault_reaction_complete).next);
  }
  apply_pending_command(channel);

  hardware_fault_ = hardware_->read(sample_);
  if (hardware_fault_.active()) detect_fault(hardware_fault_, channel);
  if (canopen::follows_setpoints(drive_state_) &&
      active_mode_ == canopen::OperationMode::cyclic_synchronous_position) {
    bool above = false;
    for (std::size_t joint = 0; joint < canopen::kJointsPerFinger && !above; ++joint) {
      if (std::fabs(sample_.following_error_rad[joint]) <= config_.following_error_window_rad) continue;
      above = true;
      if (!following_error_above_) following_error_since_ = sync.now;
      // CiA 402 0x6066: the error must stay above the window for longer than the time-out.
      if (sync.now - following_error_since_ >= config_.following_error_time_out) {
        following_error_latched_ = true;
        detect_fault({.emcy_code = canopen::emcy_code::following_error,
                      .error_register = canopen::error_register::device_profile,
                      .manufacturer = {static_cast<std::uint8_t>(joint), 0, 0, 0, 0}},
                     channel);
      }
    }
    following_error_above_ = above;
  } else {
    following_error_above_ = false;
  }
  send_feedback(sync.counter, channel);
}

void JointControllerNode::send_feedback(std::uint8_t sync_counter, can::Channel& channel) noexcept {
  canopen::JointFeedback feedback{};
  feedback.statusword = canopen::statusword_for(
      drive_state_, {.following_error = following_error_latched_});
  feedback.mode_display = active_mode_;
  // The echo is what lets the master tell this answer from a late one of an earlier SYNC.
  feedback.sync_counter = sync_counter;
  feedback.position_rad = sample_.position_rad;
  feedback.velocity_rad_per_s = sample_.velocity_rad_per_s;
  feedback.following_error_rad = sample_.following_error_rad;
  can::Frame frame{};
  if (canopen::encode_joint_feedback(node_id(), feedback, frame) != canopen::CodecStatus::ok) {
    // A reading the layout cannot carry (beyond +-10 rad, NaN, ...): never clamp it into a
    // plausible value; send no feedback and report the device as faulty.
    detect_fault({.emcy_code = canopen::emcy_code::internal_software}, channel);
    return;
  }
  send(frame, channel);
}

void JointControllerNode::on_master_heartbeat_lost(can::Channel& channel) noexcept {
  // docs/protocol.md: a joint controller takes the CiA 402 fault path (the fault is latched
  // until a fault reset after the master is back).
  const canopen::DriveTransition t = canopen::apply_event(drive_state_, DriveEvent::fault_detected);
  if (t.number != 0) transition_to(t.next);
  (void)channel;
}

void JointControllerNode::on_master_heartbeat_resumed(can::Channel& /*channel*/) noexcept {
  // Latched: cleared by the fault reset (run_command), not by the heartbeat's return.
}

canopen::JointCommand& JointControllerNode::queued_command() noexcept {
  if (!command_pending_) {
    // The set-points in force, if the drive is following any; otherwise the joints held where
    // they are (never an old or zero set-point the drive would jump to).
    if (canopen::follows_setpoints(drive_state_) && active_mode_ != canopen::OperationMode::none) {
      pending_command_ = applied_command_;
    } else {
      pending_command_ = {.mode = canopen::OperationMode::cyclic_synchronous_position,
                          .target_position_rad = sample_.position_rad};
    }
    pending_command_.controlword = previous_controlword_;
    command_pending_ = true;
  }
  return pending_command_;
}

bool JointControllerNode::read_profile_object(canopen::SdoMultiplexer m, std::int64_t& value) const noexcept {
  namespace o = canopen::object;
  using canopen::OperationMode;
  const std::size_t joint = m.sub_index == 0 ? 0 : m.sub_index - 1U;
  switch (m.index) {
    case o::cyclic_target:
      if (m.sub_index == 0) return false;
      value = received_command_.mode == OperationMode::cyclic_synchronous_velocity
                  ? counts(received_command_.target_velocity_rad_per_s[joint], canopen::kVelocityCountsPerRadPerS)
                  : counts(received_command_.target_position_rad[joint], canopen::kPositionCountsPerRad);
      return true;
    case o::following_error_short:
      if (m.sub_index == 0) return false;
      value = std::clamp<std::int64_t>(
          counts(sample_.following_error_rad[joint], canopen::kFollowingErrorCountsPerRad),
          -canopen::kFollowingErrorLimitCounts, canopen::kFollowingErrorLimitCounts);
      return true;
    case o::rpdo_timeout_cycles: value = config_.rpdo_timeout_cycles; return true;
    default: break;
  }
  std::size_t axis = 0;
  std::uint16_t base = 0;
  if (!split_axis(m.index, axis, base)) return DeviceNode::read_profile_object(m, value);
  switch (base) {
    case o::controlword: value = previous_controlword_; return true;
    case o::statusword:
      value = canopen::statusword_for(drive_state_, {.following_error = following_error_latched_});
      return true;
    case o::modes_of_operation: value = static_cast<std::int8_t>(applied_command_.mode); return true;
    case o::modes_of_operation_display: value = static_cast<std::int8_t>(active_mode_); return true;
    case o::position_actual_value: value = counts(sample_.position_rad[axis], canopen::kPositionCountsPerRad); return true;
    case o::velocity_actual_value:
      value = counts(sample_.velocity_rad_per_s[axis], canopen::kVelocityCountsPerRadPerS);
      return true;
    case o::following_error_window: value = counts(config_.following_error_window_rad, 1e6); return true;
    case o::following_error_time_out: value = config_.following_error_time_out.count(); return true;
    case o::target_position:
      value = counts(applied_command_.target_position_rad[axis], canopen::kPositionCountsPerRad);
      return true;
    case o::target_velocity:
      value = counts(applied_command_.target_velocity_rad_per_s[axis], canopen::kVelocityCountsPerRadPerS);
      return true;
    default: return false;  // the constants: quick stop option code, supported drive modes
  }
}

std::uint32_t JointControllerNode::write_profile_object(canopen::SdoMultiplexer m, std::int64_t value,
                                                        can::Channel& channel) noexcept {
  namespace o = canopen::object;
  using canopen::OperationMode;
  if (m.index == o::rpdo_timeout_cycles) {
    config_.rpdo_timeout_cycles = static_cast<std::uint8_t>(value);
    return 0;
  }
  std::size_t axis = 0;
  std::uint16_t base = 0;
  if (!split_axis(m.index, axis, base)) return DeviceNode::write_profile_object(m, value, channel);
  switch (base) {
    case o::controlword: {
      // Over SDO the drive acts on the controlword at once (CiA 402 drives do), as on an RPDO's.
      const auto word = static_cast<std::uint16_t>(value);
      run_command(canopen::decode_controlword(previous_controlword_, word), channel);
      previous_controlword_ = word;
      applied_command_.controlword = word;
      if (command_pending_) pending_command_.controlword = word;
      return 0;
    }
    case o::modes_of_operation: {
      canopen::JointCommand& command = queued_command();
      const auto mode = static_cast<OperationMode>(value);
      if (mode != command.mode) {
        // A new mode starts by holding the joints: where they are, or at rest.
        command.target_position_rad = sample_.position_rad;
        command.target_velocity_rad_per_s = {};
      }
      command.mode = mode;
      return 0;
    }
    case o::target_position:
    case o::target_velocity: {
      const bool position = base == o::target_position;
      const OperationMode mode =
          position ? OperationMode::cyclic_synchronous_position : OperationMode::cyclic_synchronous_velocity;
      canopen::JointCommand& command = queued_command();
      if (command.mode != mode) {
        command.target_position_rad = sample_.position_rad;
        command.target_velocity_rad_per_s = {};
        command.mode = mode;
      }
      if (position) {
        command.target_position_rad[axis] = static_cast<double>(value) / canopen::kPositionCountsPerRad;
      } else {
        command.target_velocity_rad_per_s[axis] = static_cast<double>(value) / canopen::kVelocityCountsPerRadPerS;
      }
      return 0;
    }
    case o::following_error_window: config_.following_error_window_rad = static_cast<double>(value) * 1e-6; return 0;
    case o::following_error_time_out: config_.following_error_time_out = std::chrono::milliseconds{value}; return 0;
    default: return canopen::sdo_abort::write_of_read_only;
  }
}

}  // namespace handrig::nodes
