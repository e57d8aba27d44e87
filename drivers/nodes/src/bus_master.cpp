#include "handrig/nodes/bus_master.hpp"

#include <stdexcept>
#include <string>

namespace handrig::nodes {

BusMaster::BusMaster(const BusMasterConfig& config, std::span<DeviceProxy* const> proxies)
    : config_{config}, proxies_{proxies.begin(), proxies.end()}, sync_counter_{config.sync_counter_overflow} {
  if (!canopen::is_valid(config.master)) throw std::invalid_argument{"BusMaster: invalid master node id"};
  if (config.heartbeat_period.count() <= 0) throw std::invalid_argument{"BusMaster: heartbeat_period must be positive"};
  for (std::size_t i = 0; i < proxies_.size(); ++i) {
    if (proxies_[i] == nullptr) throw std::invalid_argument{"BusMaster: null proxy"};
    for (std::size_t j = 0; j < i; ++j) {
      if (proxies_[j]->node() == proxies_[i]->node()) {
        throw std::invalid_argument{"BusMaster: two proxies for node " + std::to_string(proxies_[i]->node().value)};
      }
    }
  }
}

void BusMaster::send(const can::Frame& frame, can::Channel& channel) noexcept {
  if (channel.send(frame)) ++counters_.send_errors;
}

void BusMaster::send_nmt(canopen::NmtCommand command, std::uint8_t target_node, can::Channel& channel) noexcept {
  can::Frame frame{};
  if (canopen::encode_nmt({.command = command, .target_node = target_node}, frame) == canopen::CodecStatus::ok) {
    send(frame, channel);
  }
}

void BusMaster::bring_up_all() noexcept {
  for (DeviceProxy* proxy : proxies_) proxy->request_operational(true);
}

bool BusMaster::all_in(DeviceState state) const noexcept {
  for (const DeviceProxy* proxy : proxies_) {
    if (proxy->state() != state) return false;
  }
  return true;
}

void BusMaster::begin_cycle(std::chrono::microseconds now, can::Channel& channel) noexcept {
  for (DeviceProxy* proxy : proxies_) {
    if (proxy->needs_nmt_start(now, config_.nmt_start_retry)) {
      send_nmt(canopen::NmtCommand::start_remote_node, proxy->node().value, channel);
      proxy->on_nmt_start_sent(now);
    }
  }
  last_sync_counter_ = sync_counter_.next();
  can::Frame frame{};
  if (canopen::encode_sync({.counter = last_sync_counter_}, frame) == canopen::CodecStatus::ok) send(frame, channel);
  for (DeviceProxy* proxy : proxies_) proxy->begin_cycle(last_sync_counter_, now);
  if (!heartbeat_started_ || now >= next_heartbeat_) {
    if (canopen::encode_heartbeat({.producer = config_.master, .state = canopen::NmtState::operational}, frame) ==
        canopen::CodecStatus::ok) {
      send(frame, channel);
    }
    next_heartbeat_ = heartbeat_started_ ? next_heartbeat_ + config_.heartbeat_period : now + config_.heartbeat_period;
    if (next_heartbeat_ <= now) next_heartbeat_ = now + config_.heartbeat_period;
    heartbeat_started_ = true;
  }
  ++counters_.cycles;
}

void BusMaster::dispatch(const can::Frame& frame, std::chrono::microseconds received_at) noexcept {
  if (!frame.extended && !frame.remote && frame.id == canopen::kSyncCobId) {
    // Another SYNC producer: we listen (a replayed log). Its SYNC opens a cycle as ours would.
    canopen::SyncMessage sync{};
    if (canopen::decode_sync(frame, sync) == canopen::CodecStatus::ok) {
      ++counters_.syncs_observed;
      last_sync_counter_ = sync.counter;
      for (DeviceProxy* proxy : proxies_) proxy->begin_cycle(sync.counter, received_at);
      return;
    }
  }
  for (DeviceProxy* proxy : proxies_) {
    if (proxy->handle(frame, received_at)) {
      ++counters_.frames_dispatched;
      return;
    }
  }
  ++counters_.frames_unclaimed;
}

void BusMaster::poll(std::chrono::microseconds now) noexcept {
  for (DeviceProxy* proxy : proxies_) proxy->poll(now);
}

void BusMaster::receive(std::chrono::microseconds now, can::Channel& channel) noexcept {
  can::Received received{};
  while (!channel.receive(received, std::chrono::nanoseconds{0})) {
    if (received.kind == can::Received::Kind::frame && !received.own_message) dispatch(received.frame, now);
  }
  poll(now);
}

void BusMaster::end_cycle(std::chrono::microseconds now, can::Channel& channel) noexcept {
  for (DeviceProxy* proxy : proxies_) proxy->write_commands(now, channel);
}

bool BusMaster::cycle_complete() const noexcept {
  for (const DeviceProxy* proxy : proxies_) {
    if (proxy->owes_data() && !proxy->delivered()) return false;
  }
  return true;
}

void BusMaster::settle_cycle() noexcept {
  for (DeviceProxy* proxy : proxies_) proxy->settle_cycle();
}

}  // namespace handrig::nodes
