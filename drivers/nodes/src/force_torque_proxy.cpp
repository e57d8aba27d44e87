#include "handrig/nodes/force_torque_proxy.hpp"

namespace handrig::nodes {

using canopen::CodecStatus;

ForceTorqueProxy::ForceTorqueProxy(const ProxyConfig& config)
    : DeviceProxy{config, canopen::DeviceProfile::force_torque_sensor} {}

void ForceTorqueProxy::on_device_reset() noexcept {
  sample_seen_ = false;  // the sensor's counter restarts at 0
  on_time_seen_ = false;
  behind_streak_ = 0;
  reading_ = {};
}

void ForceTorqueProxy::on_cycle_begin(std::chrono::microseconds /*now*/) noexcept {
  if (!on_time_this_cycle_ && sample_seen_ && nmt_state() == canopen::NmtState::operational) {
    ++mutable_counters().cycles_without_data;
  }
  reading_.stamp.fresh = false;
  on_time_this_cycle_ = false;
}

void ForceTorqueProxy::on_process_data(const can::Frame& frame, canopen::MessageKind /*kind*/,
                                       std::chrono::microseconds received_at) noexcept {
  canopen::ForceTorqueSample sample{};
  const CodecStatus status = canopen::decode_force_torque_sample(frame, node(), sample);
  if (status != CodecStatus::ok) {
    ++mutable_counters().malformed_frames;
    drop(frame, status);
    return;
  }
  if (sample.sync_counter != cycle_sync_counter()) {
    // Modulo 2^16: 0 is the same sample again, above half the range an older one.
    const auto ahead = sample_seen_ ? static_cast<std::uint16_t>(sample.sample_counter - reading_.sample.sample_counter)
                                    : std::uint16_t{1};
    if (sample_seen_ && ahead == 0) {
      ++mutable_counters().duplicate_frames;
      return;
    }
    // Sampled at an earlier SYNC: never fresh, and kept only while nothing newer is there.
    note_late_process_data();
    if (ahead <= 0x8000U && !on_time_this_cycle_) take(sample, ahead, received_at, false);
    return;
  }
  const auto ahead = on_time_seen_ ? static_cast<std::uint16_t>(sample.sample_counter - last_on_time_counter_)
                                   : std::uint16_t{1};
  if (on_time_seen_ && ahead == 0) {
    ++mutable_counters().duplicate_frames;
    return;
  }
  if (ahead > 0x8000U) {
    // One such frame is a faulty or corrupted sender and is dropped. A run of them counting up
    // one by one is a counter that jumped (a corrupted frame that echoed this SYNC became the
    // reference, or the sensor restarted unannounced): the device's own sequence wins, so the
    // proxy follows it. Random garbage does not count up one by one.
    const bool continues = behind_streak_ > 0 && sample.sample_counter == static_cast<std::uint16_t>(behind_last_ + 1U);
    behind_streak_ = continues ? behind_streak_ + 1 : 1;
    behind_last_ = sample.sample_counter;
    if (behind_streak_ < kResyncAfterBehindSamples) {
      ++mutable_counters().stale_frames;
      return;
    }
  }
  behind_streak_ = 0;
  on_time_seen_ = true;
  last_on_time_counter_ = sample.sample_counter;
  // Samples lost since the reading held (which may be a late one newer than the reference).
  const auto after_reading = static_cast<std::uint16_t>(sample.sample_counter - reading_.sample.sample_counter);
  const std::uint16_t step = sample_seen_ && after_reading != 0 && after_reading <= 0x8000U ? after_reading : 1;
  if (on_time_this_cycle_) {
    // Two different samples both claim this SYNC (without SYNC counters every echo is 0, so a
    // late one beside the new one looks so). The newer counter wins, but not as fresh data.
    ++mutable_counters().ambiguous_cycles;
    take(sample, step, received_at, false);
    return;
  }
  on_time_this_cycle_ = true;
  note_process_data();
  take(sample, step, received_at, true);
}

void ForceTorqueProxy::take(const canopen::ForceTorqueSample& sample, std::uint16_t ahead,
                            std::chrono::microseconds received_at, bool fresh) noexcept {
  if (sample_seen_) lost_samples_ += static_cast<std::uint16_t>(ahead - 1U);
  sample_seen_ = true;
  reading_.sample = sample;
  reading_.stamp = {.sync_counter = sample.sync_counter, .received_at = received_at, .fresh = fresh};
}

void ForceTorqueProxy::write_commands(std::chrono::microseconds /*now*/, can::Channel& channel) noexcept {
  if (pending_ == Pending::none || !reachable() || nmt_state() != canopen::NmtState::operational) return;
  can::Frame frame{};
  const auto command = pending_ == Pending::tare ? canopen::ForceTorqueCommand::tare
                                                 : canopen::ForceTorqueCommand::clear_tare;
  if (canopen::encode_force_torque_command(node(), command, frame) == CodecStatus::ok) send(frame, channel);
  pending_ = Pending::none;
}

}  // namespace handrig::nodes
