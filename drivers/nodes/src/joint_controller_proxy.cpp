#include "handrig/nodes/joint_controller_proxy.hpp"

#include <algorithm>

namespace handrig::nodes {

using canopen::CodecStatus;
using canopen::DriveCommand;
using canopen::DriveState;

namespace {
bool same_payload(const can::Frame& a, const can::Frame& b) noexcept {
  return a.id == b.id && a.len == b.len && std::equal(a.data.begin(), a.data.begin() + a.len, b.data.begin());
}
}  // namespace

JointControllerProxy::JointControllerProxy(const ProxyConfig& config)
    : DeviceProxy{config, canopen::DeviceProfile::joint_controller} {}

void JointControllerProxy::enable() noexcept {
  enable_wanted_ = true;
  disable_wanted_ = false;
  request_operational(true);
}

void JointControllerProxy::disable() noexcept {
  enable_wanted_ = false;
  disable_wanted_ = true;
}

void JointControllerProxy::fault_reset() noexcept { reset_phase_ = ResetPhase::send_low; }

void JointControllerProxy::command_positions(const JointArray& position_rad) noexcept {
  command_.mode = canopen::OperationMode::cyclic_synchronous_position;
  command_.target_position_rad = position_rad;
  commanded_this_cycle_ = true;
}

void JointControllerProxy::command_velocities(const JointArray& velocity_rad_per_s) noexcept {
  command_.mode = canopen::OperationMode::cyclic_synchronous_velocity;
  command_.target_velocity_rad_per_s = velocity_rad_per_s;
  commanded_this_cycle_ = true;
}

void JointControllerProxy::on_device_reset() noexcept {
  feedback_seen_ = false;
  reading_ = {};
  reading_cycle_ = 0;
  reset_phase_ = ResetPhase::idle;
}

void JointControllerProxy::on_cycle_begin(std::chrono::microseconds /*now*/) noexcept {
  if (!on_time_this_cycle_ && nmt_state() == canopen::NmtState::operational && feedback_seen_) {
    ++mutable_counters().cycles_without_data;
  }
  reading_.stamp.fresh = false;
  on_time_this_cycle_ = false;
  ambiguous_this_cycle_ = false;
  commanded_this_cycle_ = false;
}

void JointControllerProxy::on_process_data(const can::Frame& frame, canopen::MessageKind /*kind*/,
                                           std::chrono::microseconds received_at) noexcept {
  canopen::JointFeedback feedback{};
  CodecStatus status = canopen::decode_joint_feedback(frame, node(), feedback);
  DriveState drive_state{};
  if (status == CodecStatus::ok) status = canopen::decode_statusword(feedback.statusword, drive_state);
  if (status != CodecStatus::ok) {
    ++mutable_counters().malformed_frames;
    drop(frame, status);
    return;
  }
  if (feedback.sync_counter != cycle_sync_counter()) {
    // The answer to an earlier SYNC: never this cycle's data. Its values are still the newest
    // the controller has if no later SYNC was answered yet (e.g. it arrived just before the
    // on-time frame, which then replaces it).
    note_late_process_data();
    std::uint64_t cycle = 0;
    if (find_sync_cycle(feedback.sync_counter, cycle) && (!feedback_seen_ || cycle > reading_cycle_)) {
      take(feedback, drive_state, received_at, cycle, false);
    }
    return;
  }
  if (on_time_this_cycle_) {
    if (same_payload(frame, first_frame_of_cycle_)) {
      ++mutable_counters().duplicate_frames;
    } else if (!ambiguous_this_cycle_) {
      // Two different frames both claim this SYNC (without SYNC counters every echo is 0, so a
      // late one beside the new one looks so): mark the reading not fresh rather than risk
      // presenting the older one as this cycle's.
      ++mutable_counters().ambiguous_cycles;
      reading_.stamp.fresh = false;
      ambiguous_this_cycle_ = true;
    }
    return;
  }
  on_time_this_cycle_ = true;
  first_frame_of_cycle_ = frame;
  note_process_data();
  take(feedback, drive_state, received_at, cycle_number(), true);
}

void JointControllerProxy::take(const canopen::JointFeedback& feedback, DriveState drive_state,
                                std::chrono::microseconds received_at, std::uint64_t cycle,
                                bool fresh) noexcept {
  const DriveState previous = reading_.drive_state;
  reading_.feedback = feedback;
  reading_.drive_state = drive_state;
  reading_.stamp = {.sync_counter = feedback.sync_counter, .received_at = received_at, .fresh = fresh};
  reading_cycle_ = cycle;
  feedback_seen_ = true;
  // A drive that dropped out of operation enabled on its own (quick stop, fault) stays out until
  // the controller asks again.
  if (previous == DriveState::operation_enabled && drive_state != DriveState::operation_enabled &&
      !disable_wanted_) {
    enable_wanted_ = false;
  }
}

bool JointControllerProxy::application_ready() const noexcept {
  return feedback_seen_ && reading_.drive_state == DriveState::operation_enabled;
}

bool JointControllerProxy::application_fault() const noexcept {
  return feedback_seen_ && (reading_.drive_state == DriveState::fault ||
                            reading_.drive_state == DriveState::fault_reaction_active);
}

void JointControllerProxy::write_commands(std::chrono::microseconds /*now*/, can::Channel& channel) noexcept {
  if (!reachable() || !feedback_seen_ || nmt_state() != canopen::NmtState::operational) return;
  const DriveState drive = reading_.drive_state;
  canopen::JointCommand command = command_;
  bool send_it = true;
  if (drive == DriveState::fault || drive == DriveState::fault_reaction_active) {
    // 0x0000 keeps bit 7 low, so that the reset's 0x0080 is a rising edge.
    command.controlword = reset_phase_ == ResetPhase::send_high ? canopen::controlword_for(DriveCommand::fault_reset)
                                                                : canopen::controlword_for(DriveCommand::disable_voltage);
    if (reset_phase_ == ResetPhase::send_low) {
      reset_phase_ = ResetPhase::send_high;
    } else if (reset_phase_ == ResetPhase::send_high) {
      reset_phase_ = ResetPhase::idle;
    }
  } else if (disable_wanted_) {
    command.controlword = canopen::controlword_for(DriveCommand::shutdown);
  } else if (drive == DriveState::operation_enabled) {
    command.controlword = canopen::controlword_for(DriveCommand::enable_operation);
    send_it = commanded_this_cycle_;
  } else if (!enable_wanted_) {
    return;
  } else if (drive == DriveState::switch_on_disabled) {
    command.controlword = canopen::controlword_for(DriveCommand::shutdown);
  } else if (drive == DriveState::ready_to_switch_on) {
    command.controlword = canopen::controlword_for(DriveCommand::switch_on);
  } else if (drive == DriveState::switched_on) {
    command.controlword = canopen::controlword_for(DriveCommand::enable_operation);
  } else {
    return;  // not ready to switch on, quick stop active: the drive moves by itself
  }
  if (drive != DriveState::operation_enabled) {
    // Until operation is enabled the set-point is "stay where you are", so that enabling
    // operation never makes a joint jump.
    command.mode = canopen::OperationMode::cyclic_synchronous_position;
    command.target_position_rad = reading_.feedback.position_rad;
    command.target_velocity_rad_per_s = {};
    command_.mode = command.mode;
    command_.target_position_rad = command.target_position_rad;
  }
  if (!send_it) return;
  can::Frame frame{};
  if (canopen::encode_joint_command(node(), command, frame) != CodecStatus::ok) {
    ++refused_commands_;
    return;
  }
  send(frame, channel);
}

}  // namespace handrig::nodes
