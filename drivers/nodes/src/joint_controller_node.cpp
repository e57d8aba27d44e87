#include "handrig/nodes/joint_controller_node.hpp"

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
  if (!(config.following_error_window_rad > 0.0)) {
    throw std::invalid_argument{"JointControllerNode: following_error_window_rad must be positive"};
  }
  return config;
}
}  // namespace

JointControllerNode::JointControllerNode(const JointControllerNodeConfig& config, JointHardware& hardware)
    : DeviceNode{config.node, canopen::DeviceProfile::joint_controller},
      config_{validated(config)},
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
  hardware_fault_ = {};
}

void JointControllerNode::on_receive_pdo(const can::Frame& frame, canopen::MessageKind /*kind*/,
                                         std::chrono::microseconds /*now*/, can::Channel& channel) noexcept {
  canopen::JointCommand command{};
  const canopen::CodecStatus status = canopen::decode_joint_command(frame, node_id(), command);
  if (status == canopen::CodecStatus::ok) {
    // The latest RPDO of the cycle wins; it is applied at the next SYNC (synchronous RPDO).
    pending_command_ = command;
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
  if (!canopen::follows_setpoints(drive_state_)) return;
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
    for (std::size_t joint = 0; joint < canopen::kJointsPerFinger; ++joint) {
      if (std::fabs(sample_.following_error_rad[joint]) > config_.following_error_window_rad) {
        following_error_latched_ = true;
        detect_fault({.emcy_code = canopen::emcy_code::following_error,
                      .error_register = canopen::error_register::device_profile,
                      .manufacturer = {static_cast<std::uint8_t>(joint), 0, 0, 0, 0}},
                     channel);
        break;
      }
    }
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

}  // namespace handrig::nodes
