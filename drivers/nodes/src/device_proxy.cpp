#include "handrig/nodes/device_proxy.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace handrig::nodes {

using canopen::CodecStatus;
using canopen::MessageKind;
using canopen::NmtState;

namespace {
canopen::HeartbeatConsumerConfig consumer_config(const ProxyConfig& config) {
  if (!canopen::is_valid(config.node)) {
    throw std::invalid_argument{"DeviceProxy: node id " + std::to_string(config.node.value) + " outside 1..127"};
  }
  return {.producer = config.node, .timeout = config.heartbeat_timeout};  // it checks the timeout
}
}  // namespace

DeviceProxy::DeviceProxy(const ProxyConfig& config, canopen::DeviceProfile profile)
    : config_{config}, profile_{profile}, heartbeat_{consumer_config(config)} {}

bool DeviceProxy::handle(const can::Frame& frame, std::chrono::microseconds received_at) noexcept {
  MessageKind kind{};
  const CodecStatus status = canopen::identify_message(frame, profile_, config_.node, kind);
  if (status == CodecStatus::wrong_id) return false;
  if (status == CodecStatus::ok && (kind == MessageKind::nmt || kind == MessageKind::sync)) return false;
  if (status == CodecStatus::unknown_id) {
    ++counters_.unknown_frames;
    drop(frame, status);
    return true;
  }
  if (status != CodecStatus::ok) {
    // An extended or remote frame with our node's id: malformed, but nobody else's either.
    ++counters_.malformed_frames;
    drop(frame, status);
    return true;
  }
  switch (kind) {
    case MessageKind::heartbeat: {
      canopen::HeartbeatMessage heartbeat{};
      const CodecStatus decoded = canopen::decode_heartbeat(frame, heartbeat);
      if (decoded != CodecStatus::ok) {
        ++counters_.malformed_frames;
        drop(frame, decoded);
      } else {
        ++counters_.frames_accepted;
        on_heartbeat(heartbeat, received_at);
      }
      return true;
    }
    case MessageKind::emergency: {
      canopen::EmergencyMessage emcy{};
      const CodecStatus decoded = canopen::decode_emcy(frame, emcy);
      if (decoded != CodecStatus::ok) {
        ++counters_.malformed_frames;
        drop(frame, decoded);
        return true;
      }
      ++counters_.frames_accepted;
      ++counters_.emergencies;
      last_emergency_ = emcy;
      // The error register is the device's fault state; an event EMCY carries it unchanged.
      device_error_register_ = emcy.error_register;
      return true;
    }
    case MessageKind::joint_command:
    case MessageKind::force_torque_command:
      return true;  // the master's own receive PDOs (a replayed log): not input for the controller
    case MessageKind::sdo_request:
    case MessageKind::sdo_response:
      // SDO with the node (the boot-up's, or a tool's during a run): not process data.
      ++counters_.sdo_frames;
      return true;
    default:
      // Process data, even one the profile's decoder will refuse: the device is answering.
      data_seen_this_cycle_ = true;
      answering_ = true;
      process_data_seen_ = true;
      silent_cycles_in_a_row_ = 0;
      stale_ = false;
      on_process_data(frame, kind, received_at);
      return true;
  }
}

void DeviceProxy::on_heartbeat(const canopen::HeartbeatMessage& heartbeat,
                               std::chrono::microseconds received_at) noexcept {
  heartbeat_.on_heartbeat(heartbeat, received_at);
  seen_ = true;
  lost_ = false;
  if (heartbeat.state == NmtState::boot_up) {
    // A restart: the device is pre-operational with no fault and no application state.
    ++counters_.boot_ups;
    nmt_state_ = canopen::after_boot_up(NmtState::boot_up);
    device_error_register_ = 0;
    nmt_start_sent_ = false;
    // Pre-operational again: it owes no process data until it has sent some.
    process_data_seen_ = false;
    silent_cycles_in_a_row_ = 0;
    stale_ = false;
    on_device_reset();
    return;
  }
  nmt_state_ = heartbeat.state;
}

void DeviceProxy::poll(std::chrono::microseconds now) noexcept {
  if (heartbeat_.poll(now) == canopen::HeartbeatEvent::timed_out) {
    ++counters_.heartbeat_timeouts;
    lost_ = true;
  }
}

void DeviceProxy::begin_cycle(std::uint8_t sync_counter, std::chrono::microseconds now) noexcept {
  settle_staleness();
  cycle_sync_counter_ = sync_counter;
  ++cycles_;
  sync_history_[cycles_ % kSyncHistoryLength] = sync_counter;
  on_cycle_begin(now);
  data_seen_this_cycle_ = false;
  expected_this_cycle_ = data_expected();
  const DeviceState s = state();
  owes_data_ = s != DeviceState::lost && s != DeviceState::unconfigured && data_due();
}

void DeviceProxy::settle_staleness() noexcept {
  // Process data of the cycle already ended the run (handle); a cycle that expected none, or
  // one in which the heartbeat consumer has the device lost, neither adds to it nor ends it.
  if (data_seen_this_cycle_ || !expected_this_cycle_) return;
  if (silent_cycles_in_a_row_ < std::numeric_limits<std::uint32_t>::max()) ++silent_cycles_in_a_row_;
  if (!stale_ && config_.staleness_budget_cycles != kNoStalenessBudget &&
      silent_cycles_in_a_row_ > config_.staleness_budget_cycles) {
    stale_ = true;
    ++counters_.staleness_timeouts;
  }
}

bool DeviceProxy::data_due() const noexcept { return answering_ && nmt_state_ != NmtState::stopped; }

bool DeviceProxy::data_expected() const noexcept {
  return process_data_seen_ && !lost_ && nmt_state_ == NmtState::operational;
}

void DeviceProxy::on_data_missed() noexcept {
  if (!data_seen_this_cycle_) answering_ = false;
}

void DeviceProxy::settle_cycle() noexcept {
  if (owes_data_ && !delivered()) on_data_missed();
}

bool DeviceProxy::find_sync_cycle(std::uint8_t sync_counter, std::uint64_t& cycle) const noexcept {
  // 0 is what every SYNC without counter carries: it dates nothing.
  if (sync_counter == 0) return false;
  const std::uint64_t remembered = cycles_ < kSyncHistoryLength ? cycles_ : kSyncHistoryLength;
  for (std::uint64_t age = 0; age < remembered; ++age) {
    const std::uint64_t candidate = cycles_ - age;
    if (sync_history_[candidate % kSyncHistoryLength] == sync_counter) {
      cycle = candidate;
      return true;
    }
  }
  return false;
}

std::optional<std::uint32_t> DeviceProxy::sync_age_cycles(std::uint8_t sync_counter) const noexcept {
  std::uint64_t cycle = 0;
  if (!find_sync_cycle(sync_counter, cycle)) return std::nullopt;
  return static_cast<std::uint32_t>(cycles_ - cycle);
}

void DeviceProxy::write_commands(std::chrono::microseconds /*now*/, can::Channel& /*channel*/) noexcept {}

bool DeviceProxy::needs_nmt_start(std::chrono::microseconds now,
                                  std::chrono::microseconds retry_interval) const noexcept {
  if (!operational_wanted_ || !reachable()) return false;
  if (nmt_state_ != NmtState::pre_operational && nmt_state_ != NmtState::stopped) return false;
  // The heartbeat that confirms the start comes up to one period later: do not repeat at once.
  return !nmt_start_sent_ || now - nmt_start_sent_at_ >= retry_interval;
}

void DeviceProxy::on_nmt_start_sent(std::chrono::microseconds now) noexcept {
  nmt_start_sent_ = true;
  nmt_start_sent_at_ = now;
}

DeviceState DeviceProxy::state() const noexcept {
  if (lost_ || stale_) return DeviceState::lost;
  if (!seen_) return DeviceState::unconfigured;
  if (device_error_register_ != 0 || application_fault()) return DeviceState::fault;
  if (nmt_state_ == NmtState::operational && application_ready()) return DeviceState::operational;
  return DeviceState::pre_operational;
}

void DeviceProxy::drop(const can::Frame& frame, CodecStatus reason) noexcept {
  if (config_.diagnostics != nullptr) {
    config_.diagnostics->on_dropped_frame(
        {.node = config_.node, .cob_id = frame.id, .length = frame.len, .reason = reason});
  }
}

void DeviceProxy::note_process_data() noexcept {
  ++counters_.frames_accepted;
  seen_ = true;
  nmt_state_ = NmtState::operational;
}

void DeviceProxy::note_late_process_data() noexcept {
  ++counters_.late_frames;
  seen_ = true;
  nmt_state_ = NmtState::operational;
}

void DeviceProxy::send(const can::Frame& frame, can::Channel& channel) noexcept {
  // A failed send is the channel's to count (ChannelCounters::frames_given_up).
  (void)channel.send(frame);
}

}  // namespace handrig::nodes
