#include "handrig/nodes/device_node.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace handrig::nodes {

using canopen::MessageKind;
using canopen::NmtState;

namespace {

canopen::HeartbeatConsumerConfig master_consumer_config(const NodeConfig& config) {
  // With supervision off the consumer is never fed, so it stays "waiting" for ever; it still
  // needs a valid configuration.
  const auto timeout = config.master_heartbeat_timeout.count() > 0 ? config.master_heartbeat_timeout
                                                                   : std::chrono::microseconds{1};
  return {.producer = config.master, .timeout = timeout};
}

const NodeConfig& validated(const NodeConfig& config) {
  if (!canopen::is_valid(config.node)) {
    throw std::invalid_argument{"DeviceNode: node id " + std::to_string(config.node.value) +
                                " outside 1..127"};
  }
  // 0x1017 carries whole milliseconds up to 65535 (and 0, "no heartbeat", is refused there).
  if (config.heartbeat_period.count() <= 0 || config.heartbeat_period.count() % 1000 != 0 ||
      config.heartbeat_period > std::chrono::milliseconds{0xFFFF}) {
    throw std::invalid_argument{"DeviceNode: heartbeat_period must be a whole number of ms in 1..65535"};
  }
  if (config.master_heartbeat_timeout.count() < 0 || config.master_heartbeat_timeout.count() % 1000 != 0 ||
      config.master_heartbeat_timeout > std::chrono::milliseconds{0xFFFF}) {
    throw std::invalid_argument{"DeviceNode: master_heartbeat_timeout must be a whole number of ms in 0..65535"};
  }
  if (!canopen::is_valid(config.master)) throw std::invalid_argument{"DeviceNode: master node id outside 1..127"};
  if (config.sdo_timeout.count() <= 0) throw std::invalid_argument{"DeviceNode: sdo_timeout must be positive"};
  return config;
}

canopen::DeviceIdentity identity_of(const NodeConfig& config, canopen::DeviceProfile profile) {
  if (config.identity) return *config.identity;
  canopen::DeviceIdentity identity = canopen::default_identity(profile);
  identity.serial_number = config.node.value;
  return identity;
}

/// Little-endian bytes of an integer entry <-> its value (sign extended for the integerN types).
void store_integer(std::int64_t value, std::uint32_t size, std::span<std::uint8_t> out) noexcept {
  const auto bits = static_cast<std::uint64_t>(value);
  for (std::uint32_t i = 0; i < size; ++i) out[i] = static_cast<std::uint8_t>(bits >> (8U * i));
}

std::int64_t load_integer(canopen::SdoDataType type, std::span<const std::uint8_t> bytes) noexcept {
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) bits |= std::uint64_t{bytes[i]} << (8U * i);
  switch (type) {
    case canopen::SdoDataType::integer8: return static_cast<std::int8_t>(bits);
    case canopen::SdoDataType::integer16: return static_cast<std::int16_t>(bits);
    case canopen::SdoDataType::integer32: return static_cast<std::int32_t>(bits);
    default: return static_cast<std::int64_t>(bits);
  }
}

constexpr bool is_communication_object(std::uint16_t index) noexcept { return index >= 0x1000 && index <= 0x1FFF; }

}  // namespace

DeviceNode::ServedDictionary::ServedDictionary(DeviceNode& node) : node_{&node} {
  for (const canopen::DictionaryEntry& e : node.dictionary_->entries()) {
    largest_ = std::max(largest_, canopen::capacity(e.entry));
  }
}

std::uint32_t DeviceNode::ServedDictionary::find(canopen::SdoMultiplexer multiplexer,
                                                 canopen::SdoEntry& entry) const noexcept {
  if (const canopen::DictionaryEntry* e = node_->dictionary_->find(multiplexer)) {
    entry = e->entry;
    return 0;
  }
  return node_->dictionary_->has_index(multiplexer.index) ? canopen::sdo_abort::sub_index_does_not_exist
                                                          : canopen::sdo_abort::object_does_not_exist;
}

DeviceNode::DeviceNode(const NodeConfig& config, canopen::DeviceProfile profile)
    : initial_config_{validated(config)},
      config_{config},
      profile_{profile},
      dictionary_{&canopen::device_dictionary(profile)},
      identity_{identity_of(config, profile)},
      sync_tracker_{config.sync_counter_overflow},
      master_heartbeat_{master_consumer_config(config)},
      watch_master_{config.master_heartbeat_timeout.count() > 0},
      served_dictionary_{*this},
      sdo_server_{config.node, served_dictionary_} {}

void DeviceNode::step(std::chrono::microseconds now, can::Channel& channel) noexcept {
  poll(now, channel);
  can::Received received{};
  while (!channel.receive(received, std::chrono::nanoseconds{0})) {
    if (received.kind == can::Received::Kind::frame && !received.own_message) {
      handle(received.frame, now, channel);
    }
  }
  poll(now, channel);
}

void DeviceNode::poll(std::chrono::microseconds now, can::Channel& channel) noexcept {
  if (boot_up_pending_) boot(now, channel);
  if (now >= next_heartbeat_) {
    can::Frame frame{};
    if (canopen::encode_heartbeat({.producer = config_.node, .state = nmt_state_}, frame) ==
        canopen::CodecStatus::ok) {
      send(frame, channel);
    }
    // A caller that fell behind by more than a period sends one heartbeat, not a burst.
    next_heartbeat_ += config_.heartbeat_period;
    if (next_heartbeat_ <= now) next_heartbeat_ = now + config_.heartbeat_period;
  }
  if (sdo_server_.state() != canopen::SdoServerState::idle && now - sdo_last_request_ >= config_.sdo_timeout) {
    can::Frame response{};
    if (sdo_server_.on_timeout(response).has_response()) {
      ++counters_.sdo_aborts_sent;
      send(response, channel);
    }
  }
  if (watch_master_ && master_heartbeat_.poll(now) == canopen::HeartbeatEvent::timed_out) {
    raise_fault({.emcy_code = canopen::emcy_code::heartbeat_error,
                 .error_register = canopen::error_register::communication},
                channel);
    on_master_heartbeat_lost(channel);
  }
}

void DeviceNode::boot(std::chrono::microseconds now, can::Channel& channel) noexcept {
  boot_up_pending_ = false;
  can::Frame frame{};
  if (canopen::encode_heartbeat({.producer = config_.node, .state = NmtState::boot_up}, frame) ==
      canopen::CodecStatus::ok) {
    send(frame, channel);
  }
  // The first heartbeat follows one period after the boot-up message (CiA 301).
  next_heartbeat_ = now + config_.heartbeat_period;
  enter(canopen::after_boot_up(NmtState::boot_up), channel);
}

void DeviceNode::handle(const can::Frame& frame, std::chrono::microseconds now,
                        can::Channel& channel) noexcept {
  if (boot_up_pending_) boot(now, channel);
  // The master's heartbeat is another node's frame: look at it before the dispatch on our id.
  if (frame.id == canopen::cob_id(canopen::FunctionCode::heartbeat, config_.master)) {
    canopen::HeartbeatMessage heartbeat{};
    if (watch_master_ && canopen::decode_heartbeat(frame, heartbeat) == canopen::CodecStatus::ok &&
        master_heartbeat_.on_heartbeat(heartbeat, now) == canopen::HeartbeatEvent::resumed) {
      on_master_heartbeat_resumed(channel);
    }
    return;
  }
  MessageKind kind{};
  const canopen::CodecStatus status = canopen::identify_message(frame, profile_, config_.node, kind);
  if (status == canopen::CodecStatus::wrong_id) return;  // another node's frame
  ++counters_.frames_handled;
  if (status == canopen::CodecStatus::unknown_id) {
    ++counters_.unknown_frames;
    return;
  }
  if (status != canopen::CodecStatus::ok) {
    ++counters_.malformed_frames;
    return;
  }
  switch (kind) {
    case MessageKind::nmt: handle_nmt(frame, now, channel); return;
    case MessageKind::sync: handle_sync(frame, now, channel); return;
    case MessageKind::sdo_request: handle_sdo(frame, now, channel); return;
    case MessageKind::joint_command:
    case MessageKind::force_torque_command:
      // PDOs are exchanged in operational only (CiA 301); elsewhere they are ignored.
      if (nmt_state_ == NmtState::operational) on_receive_pdo(frame, kind, now, channel);
      return;
    default:
      return;  // our own transmit objects (seen in a replay or with own messages): not input
  }
}

void DeviceNode::handle_nmt(const can::Frame& frame, std::chrono::microseconds now,
                            can::Channel& channel) noexcept {
  canopen::NmtMessage message{};
  if (canopen::decode_nmt(frame, message) != canopen::CodecStatus::ok) {
    ++counters_.malformed_frames;
    return;
  }
  if (!canopen::addresses(message, config_.node)) return;
  const NmtState next = canopen::next_nmt_state(nmt_state_, message.command);
  if (next == NmtState::boot_up) {
    if (message.command == canopen::NmtCommand::reset_node) {
      active_fault_count_ = 0;  // the application restarts with no fault history
      error_history_count_ = 0;
      on_reset_application();
    }
    // Both resets restore the communication objects (CiA 301), so what a master wrote by SDO
    // lasts until the next reset, as on a device without non-volatile storage.
    reset_communication();
    sync_tracker_.reset();
    enter(NmtState::boot_up, channel);
    boot(now, channel);
    return;
  }
  enter(next, channel);
}

void DeviceNode::enter(NmtState next, can::Channel& channel) noexcept {
  const NmtState previous = nmt_state_;
  if (previous == next) return;
  nmt_state_ = next;
  // A new period of operation starts a new SYNC sequence: a gap across a stop is no gap.
  if (next == NmtState::operational) sync_tracker_.reset();
  on_nmt_state_changed(previous, next, channel);
}

void DeviceNode::on_nmt_state_changed(NmtState /*from*/, NmtState /*to*/, can::Channel& /*channel*/) noexcept {}

void DeviceNode::handle_sync(const can::Frame& frame, std::chrono::microseconds now,
                             can::Channel& channel) noexcept {
  canopen::SyncMessage sync{};
  if (canopen::decode_sync(frame, sync) != canopen::CodecStatus::ok) {
    ++counters_.malformed_frames;
    if (nmt_state_ == NmtState::operational || nmt_state_ == NmtState::pre_operational) {
      signal_event(canopen::emcy_code::sync_length_error, {canopen::kEmcyWholeDevice, 0, 0, 0, 0}, channel);
    }
    return;
  }
  if (nmt_state_ != NmtState::operational) return;
  if (sync.counter != 0) {
    const canopen::SyncObservation observation = sync_tracker_.observe(sync.counter);
    if (observation.status == canopen::SyncCounterStatus::out_of_range) {
      ++counters_.malformed_frames;
      return;  // not a SYNC of this network's sequence: no cycle
    }
    if (observation.status == canopen::SyncCounterStatus::gap) {
      counters_.sync_cycles_missed += observation.missed_cycles;
      signal_event(canopen::emcy_code::sync_cycle_missed,
                   {canopen::kEmcyWholeDevice, observation.missed_cycles, 0, 0, 0}, channel);
    }
  }
  ++counters_.syncs_processed;
  last_sync_echo_ = sync.counter;
  on_sync({.counter = sync.counter, .now = now}, channel);
}

void DeviceNode::handle_sdo(const can::Frame& frame, std::chrono::microseconds now, can::Channel& channel) noexcept {
  // CiA 301: SDO is served in pre-operational and operational, not in stopped.
  if (nmt_state_ == NmtState::stopped) return;
  ++counters_.sdo_requests;
  sdo_last_request_ = now;
  sdo_channel_ = &channel;
  can::Frame response{};
  const canopen::SdoServerStep step = sdo_server_.on_request(frame, response);
  sdo_channel_ = nullptr;
  if (step.status != canopen::CodecStatus::ok) ++counters_.malformed_frames;
  if (step.outcome == canopen::SdoOutcome::aborted) ++counters_.sdo_aborts_sent;
  if (step.has_response()) send(response, channel);
}

void DeviceNode::reset_communication() noexcept {
  config_.heartbeat_period = initial_config_.heartbeat_period;
  config_.master_heartbeat_timeout = initial_config_.master_heartbeat_timeout;
  config_.master = initial_config_.master;
  config_.sync_counter_overflow = initial_config_.sync_counter_overflow;
  sync_tracker_ = canopen::SyncCounterTracker{config_.sync_counter_overflow};
  configure_master_consumer();
}

void DeviceNode::configure_master_consumer() noexcept {
  // Valid by construction: the producer is 1..127 and the timeout at least 1 us.
  master_heartbeat_ = canopen::HeartbeatConsumer{master_consumer_config(config_)};
  watch_master_ = config_.master_heartbeat_timeout.count() > 0;
}

std::uint32_t DeviceNode::read_object(canopen::SdoMultiplexer multiplexer, std::span<std::uint8_t> out,
                                      std::uint32_t& length) noexcept {
  const canopen::DictionaryEntry* e = dictionary_->find(multiplexer);
  if (e == nullptr) return canopen::sdo_abort::object_does_not_exist;
  if (!canopen::is_integer(e->entry.type)) {
    // The strings are constants of the dictionary.
    if (out.size() < e->default_text.size()) return canopen::sdo_abort::general_error;
    std::copy(e->default_text.begin(), e->default_text.end(), out.begin());
    length = static_cast<std::uint32_t>(e->default_text.size());
    return 0;
  }
  // An object without a value of its own (a constant, a mapping entry) reads its default.
  const std::int64_t default_value = e->default_value + (e->plus_node_id ? config_.node.value : 0);
  std::int64_t value = default_value;
  const bool own = is_communication_object(multiplexer.index) ? read_communication_object(multiplexer, value)
                                                              : read_profile_object(multiplexer, value);
  if (!own) value = default_value;
  const std::uint32_t size = canopen::fixed_size(e->entry.type);
  if (out.size() < size) return canopen::sdo_abort::general_error;
  store_integer(value, size, out);
  length = size;
  return 0;
}

std::uint32_t DeviceNode::write_object(canopen::SdoMultiplexer multiplexer,
                                       std::span<const std::uint8_t> value) noexcept {
  const canopen::DictionaryEntry* e = dictionary_->find(multiplexer);
  if (e == nullptr) return canopen::sdo_abort::object_does_not_exist;
  // Every writable entry of the dictionaries is an integer (the strings are constants).
  if (!canopen::is_integer(e->entry.type)) return canopen::sdo_abort::write_of_read_only;
  const std::int64_t number = load_integer(e->entry.type, value);
  if (is_communication_object(multiplexer.index)) return write_communication_object(multiplexer, number);
  if (sdo_channel_ == nullptr) return canopen::sdo_abort::general_error;
  return write_profile_object(multiplexer, number, *sdo_channel_);
}

bool DeviceNode::read_communication_object(canopen::SdoMultiplexer m, std::int64_t& value) const noexcept {
  namespace o = canopen::object;
  switch (m.index) {
    case o::error_register: value = error_register(); return true;
    case o::pre_defined_error_field:
      // An empty field reads 0.
      value = m.sub_index == 0 ? error_history_count_
              : m.sub_index <= error_history_count_ ? error_history_[m.sub_index - 1U] : 0;
      return true;
    case o::consumer_heartbeat_time:
      if (m.sub_index != 1) return false;
      value = (std::int64_t{config_.master.value} << 16) |
              std::chrono::duration_cast<std::chrono::milliseconds>(config_.master_heartbeat_timeout).count();
      return true;
    case o::producer_heartbeat_time:
      value = std::chrono::duration_cast<std::chrono::milliseconds>(config_.heartbeat_period).count();
      return true;
    case o::identity:
      switch (m.sub_index) {
        case 1: value = identity_.vendor_id; return true;
        case 2: value = identity_.product_code; return true;
        case 3: value = identity_.revision_number; return true;
        case 4: value = identity_.serial_number; return true;
        default: return false;
      }
    case o::sync_counter_overflow: value = config_.sync_counter_overflow; return true;
    default: return false;
  }
}

std::uint32_t DeviceNode::write_communication_object(canopen::SdoMultiplexer m, std::int64_t value) noexcept {
  namespace o = canopen::object;
  switch (m.index) {
    case o::pre_defined_error_field:
      // CiA 301: only 0 may be written, and it clears the history.
      if (m.sub_index != 0 || value != 0) return canopen::sdo_abort::value_range_exceeded;
      error_history_count_ = 0;
      return 0;
    case o::cob_id_sync: return 0;  // the one value the entry's range admits: nothing changes
    case o::consumer_heartbeat_time: {
      const auto producer = static_cast<std::uint8_t>((value >> 16) & 0xFF);
      const auto time_ms = value & 0xFFFF;
      if (time_ms != 0 && !canopen::is_valid(canopen::NodeId{producer})) {
        return canopen::sdo_abort::value_range_exceeded;
      }
      // Supervised by one consumer: the master's (a producer 0 with time 0 switches it off).
      if (time_ms != 0) config_.master = canopen::NodeId{producer};
      config_.master_heartbeat_timeout = std::chrono::milliseconds{time_ms};
      configure_master_consumer();
      return 0;
    }
    case o::producer_heartbeat_time:
      config_.heartbeat_period = std::chrono::milliseconds{value};
      return 0;
    case o::sync_counter_overflow:
      // CiA 301 lets the value change only while no SYNC sequence is being followed.
      if (nmt_state_ == NmtState::operational) return canopen::kSdoAbortDeviceState;
      config_.sync_counter_overflow = static_cast<std::uint8_t>(value);
      sync_tracker_ = canopen::SyncCounterTracker{config_.sync_counter_overflow};
      return 0;
    default: return canopen::sdo_abort::write_of_read_only;
  }
}

bool DeviceNode::read_profile_object(canopen::SdoMultiplexer multiplexer, std::int64_t& value) const noexcept {
  if (multiplexer.index == canopen::object::sync_counter_echo) {
    value = last_sync_echo_;
    return true;
  }
  return false;
}

std::uint32_t DeviceNode::write_profile_object(canopen::SdoMultiplexer /*multiplexer*/, std::int64_t /*value*/,
                                               can::Channel& /*channel*/) noexcept {
  return canopen::sdo_abort::write_of_read_only;
}

void DeviceNode::on_master_heartbeat_lost(can::Channel& /*channel*/) noexcept {}

void DeviceNode::on_master_heartbeat_resumed(can::Channel& channel) noexcept {
  clear_fault(canopen::emcy_code::heartbeat_error, channel);
}

bool DeviceNode::master_heartbeat_alive() const noexcept {
  return master_heartbeat_.status() != canopen::HeartbeatStatus::timed_out;
}

std::uint8_t DeviceNode::error_register() const noexcept {
  std::uint8_t bits = 0;
  for (std::size_t i = 0; i < active_fault_count_; ++i) {
    bits = static_cast<std::uint8_t>(bits | active_faults_[i].error_register);
  }
  // CiA 301: the generic bit is set whenever any error is present.
  if (active_fault_count_ != 0) bits = static_cast<std::uint8_t>(bits | canopen::error_register::generic);
  return bits;
}

bool DeviceNode::fault_active(std::uint16_t emcy_code) const noexcept {
  for (std::size_t i = 0; i < active_fault_count_; ++i) {
    if (active_faults_[i].code == emcy_code) return true;
  }
  return false;
}

bool DeviceNode::raise_fault(const HardwareFault& fault, can::Channel& channel) noexcept {
  if (!fault.active() || fault_active(fault.emcy_code)) return false;
  if (active_fault_count_ == kMaxActiveFaults) return false;  // already in fault; nothing new to do
  active_faults_[active_fault_count_++] = {fault.emcy_code, fault.error_register};
  send_emcy(fault.emcy_code, error_register(), fault.manufacturer, channel);
  return true;
}

void DeviceNode::clear_fault(std::uint16_t emcy_code, can::Channel& channel) noexcept {
  for (std::size_t i = 0; i < active_fault_count_; ++i) {
    if (active_faults_[i].code != emcy_code) continue;
    active_faults_[i] = active_faults_[active_fault_count_ - 1];
    --active_fault_count_;
    if (active_fault_count_ == 0) {
      send_emcy(canopen::emcy_code::error_reset, 0, {}, channel);
    }
    return;
  }
}

void DeviceNode::clear_all_faults(can::Channel& channel) noexcept {
  if (active_fault_count_ == 0) return;
  active_fault_count_ = 0;
  send_emcy(canopen::emcy_code::error_reset, 0, {}, channel);
}

void DeviceNode::signal_event(std::uint16_t emcy_code, const std::array<std::uint8_t, 5>& manufacturer,
                              can::Channel& channel) noexcept {
  send_emcy(emcy_code, error_register(), manufacturer, channel);
}

void DeviceNode::send_emcy(std::uint16_t code, std::uint8_t error_register_bits,
                           const std::array<std::uint8_t, 5>& manufacturer, can::Channel& channel) noexcept {
  // CiA 301: no EMCY in stopped (nor before the boot-up message).
  if (nmt_state_ == NmtState::stopped || nmt_state_ == NmtState::boot_up) return;
  can::Frame frame{};
  const canopen::EmergencyMessage message{.producer = config_.node,
                                          .error_code = code,
                                          .error_register = error_register_bits,
                                          .manufacturer = manufacturer};
  if (canopen::encode_emcy(message, frame) != canopen::CodecStatus::ok) return;
  // Object 0x1003: the history keeps the errors, not their clearing.
  if (code != canopen::emcy_code::error_reset) {
    std::copy_backward(error_history_.begin(), error_history_.end() - 1, error_history_.end());
    error_history_[0] = code | (std::uint32_t{manufacturer[0]} << 16) | (std::uint32_t{manufacturer[1]} << 24);
    if (error_history_count_ < error_history_.size()) ++error_history_count_;
  }
  ++counters_.emergencies_sent;
  send(frame, channel);
}

void DeviceNode::send(const can::Frame& frame, can::Channel& channel) noexcept {
  if (channel.send(frame)) ++counters_.send_errors;
}

}  // namespace handrig::nodes
