#include "handrig/bus_hand/bus_hand.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/tactile.hpp"
#include "handrig/nodes/sdo_requester.hpp"

namespace handrig::bus_hand {
namespace {

using namespace std::chrono_literals;

constexpr std::size_t kJoint{0};
constexpr std::size_t kForceTorque{1};

constexpr std::size_t device_index(std::size_t finger, std::size_t kind) noexcept { return 3 * finger + kind; }

void check(const BusHandConfig& config) {
  if (config.period.count() <= 0) throw std::invalid_argument{"BusHandConfig.period must be > 0"};
  if (config.receive_wait.count() < 0) throw std::invalid_argument{"BusHandConfig.receive_wait must be >= 0"};
  if (config.tactile_period_sync_cycles < canopen::kTactileFramesPerScan)
    throw std::invalid_argument{"BusHandConfig.tactile_period_sync_cycles must be >= 5"};
  if (config.tactile_period_sync_cycles > 1000)
    throw std::invalid_argument{"BusHandConfig.tactile_period_sync_cycles must be <= 1000 (object 0x2200)"};
  // CiA 301: a consumer time must exceed its producer's period.
  if (config.device_heartbeat_period.count() < 1 || config.device_heartbeat_period.count() > 0xFFFF)
    throw std::invalid_argument{"BusHandConfig.device_heartbeat_period must be 1..65535 ms"};
  if (config.heartbeat_timeout <= config.device_heartbeat_period)
    throw std::invalid_argument{"BusHandConfig.heartbeat_timeout must exceed device_heartbeat_period"};
  if (config.master_heartbeat_consumer_time.count() > 0xFFFF ||
      config.master_heartbeat_consumer_time <= config.master.heartbeat_period)
    throw std::invalid_argument{"BusHandConfig.master_heartbeat_consumer_time must exceed master.heartbeat_period "
                                "and be at most 65535 ms"};
  if (config.sdo_response_timeout.count() <= 0)
    throw std::invalid_argument{"BusHandConfig.sdo_response_timeout must be > 0"};
}

nodes::JointArray to_array(const grasp_controller::FingerJoints& q) noexcept {
  nodes::JointArray out{};
  for (std::size_t j{0}; j < out.size(); ++j) out[j] = q(static_cast<Eigen::Index>(j));
  return out;
}

}  // namespace

grasp_controller::GraspControllerConfig controller_config_on_bus(const grasp_controller::GraspControllerConfig& controller,
                                                        std::chrono::microseconds period) {
  if (period.count() <= 0) throw std::invalid_argument{"controller_config_on_bus: the period must be > 0"};
  grasp_controller::GraspControllerConfig c{controller};
  // The bus carries 8-bit taxel codes of kTactilePressureKpaPerCount (docs/protocol.md). This
  // layer may not link rig/, so it takes the bus's scale from drivers/canopen, the same constant
  // rig_resolve::bus_tactile_scale() gives the in-process run: the scale's one definition.
  c.manipulation.tactile.pascal_per_count = canopen::kTactilePressureKpaPerCount * 1e3;
  c.manipulation.joints.cycle_s = static_cast<double>(period.count()) * 1e-6;
  return c;
}

BusHand::BusHand(const BusHandConfig& config, std::span<can::Channel* const> channels,
                 nodes::DiagnosticSink* diagnostics)
    : config_{config}, channels_{channels.begin(), channels.end()} {
  check(config);
  const std::size_t wanted{config.layout == BusLayout::one_bus ? 1U : kFingers};
  if (channels_.size() != wanted) {
    throw std::invalid_argument{"BusHand: the layout needs " + std::to_string(wanted) + " channel(s), got " +
                                std::to_string(channels_.size())};
  }
  for (const can::Channel* c : channels_) {
    if (c == nullptr) throw std::invalid_argument{"BusHand: null channel"};
  }
  channel_proxies_.resize(channels_.size());
  for (std::size_t f{0}; f < kFingers; ++f) {
    const auto proxy_config = [&](canopen::NodeId node) {
      return nodes::ProxyConfig{.node = node,
                                .heartbeat_timeout = config.heartbeat_timeout,
                                .staleness_budget_cycles = config.staleness_budget_cycles,
                                .diagnostics = diagnostics};
    };
    FingerProxies& p{fingers_[f]};
    p.joint = std::make_unique<nodes::JointControllerProxy>(proxy_config(canopen::joint_controller_node(f)));
    p.force_torque = std::make_unique<nodes::ForceTorqueProxy>(proxy_config(canopen::force_torque_node(f)));
    p.tactile = std::make_unique<nodes::TactileProxy>(
        proxy_config(canopen::tactile_node(f)),
        canopen::TactileScanSchedule{.period_sync_cycles = config.tactile_period_sync_cycles});
    std::vector<nodes::DeviceProxy*>& on_channel{channel_proxies_[channel_of(f)]};
    on_channel.push_back(p.joint.get());
    on_channel.push_back(p.force_torque.get());
    on_channel.push_back(p.tactile.get());
  }
  for (std::size_t c{0}; c < channels_.size(); ++c)
    masters_.push_back(std::make_unique<nodes::BusMaster>(config.master, channel_proxies_[c]));
}

BusHand::~BusHand() = default;

std::size_t BusHand::channel_of(std::size_t finger) const noexcept {
  return config_.layout == BusLayout::one_bus ? 0U : finger;
}

double BusHand::time_s(std::chrono::microseconds now) const noexcept {
  return static_cast<double>((now - started_at_).count()) * 1e-6;
}

const nodes::DeviceProxy& BusHand::device(std::size_t d) const noexcept {
  const FingerProxies& p{fingers_[d / 3]};
  switch (d % 3) {
    case kJoint: return *p.joint;
    case kForceTorque: return *p.force_torque;
    default: return *p.tactile;
  }
}

grasp_controller::FingerHealth BusHand::health(std::size_t f) const noexcept {
  grasp_controller::FingerHealth h{};
  h.operational = true;
  for (std::size_t d{0}; d < 3; ++d) {
    const nodes::DeviceState s{device(device_index(f, d)).state()};
    h.operational = h.operational && s == nodes::DeviceState::operational;
    h.lost = h.lost || s == nodes::DeviceState::lost;
    h.faulted = h.faulted || s == nodes::DeviceState::fault;
  }
  return h;
}

void BusHand::start(std::chrono::microseconds now) noexcept {
  started_at_ = now;
  for (auto& m : masters_) m->bring_up_all();
  for (FingerProxies& p : fingers_) p.joint->enable();
}

void BusHand::poll(std::chrono::microseconds now) noexcept {
  for (std::size_t c{0}; c < channels_.size(); ++c) masters_[c]->receive(now, *channels_[c]);
}

bool BusHand::receive(std::chrono::microseconds now) noexcept {
  const auto deadline{std::chrono::steady_clock::now() + config_.receive_wait};
  bool complete{true};
  for (std::size_t c{0}; c < channels_.size(); ++c) {
    can::Channel& channel{*channels_[c]};
    nodes::BusMaster& master{*masters_[c]};
    can::Received r{};
    // Wait on the channel (poll with a time-out) until this SYNC's TPDOs are in.
    while (!master.cycle_complete()) {
      const auto left{std::max(std::chrono::nanoseconds{0},
                               std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now()))};
      const std::error_code error{channel.receive(r, left)};
      if (error) {
        if (error != std::errc::timed_out) ++counters_.receive_errors;
        break;
      }
      if (r.kind != can::Received::Kind::frame || r.own_message) continue;
      ++counters_.frames_received;
      master.dispatch(r.frame, now);
    }
    complete = complete && master.cycle_complete();
    drain(c, now);  // whatever else is pending (heartbeats, EMCY), without waiting
    master.poll(now);
    master.settle_cycle();
  }
  if (!complete) ++counters_.incomplete_cycles;
  return complete;
}

void BusHand::fill_inputs(std::chrono::microseconds now, grasp_controller::ControllerInputs& inputs) const noexcept {
  inputs.time_s = time_s(now);
  for (std::size_t f{0}; f < kFingers; ++f) {
    const FingerProxies& p{fingers_[f]};
    grasp_controller::FingerReadings& r{inputs.fingers[f]};
    const nodes::JointReading& joint{p.joint->reading()};
    for (std::size_t j{0}; j < joint.feedback.position_rad.size(); ++j)
      r.q_rad(static_cast<Eigen::Index>(j)) = joint.feedback.position_rad[j];
    r.joints_fresh = joint.stamp.fresh;

    const nodes::ForceTorqueReading& ft{p.force_torque->reading()};
    for (std::size_t a{0}; a < 3; ++a) {
      r.wrench_s(static_cast<Eigen::Index>(a)) = ft.sample.force_n[a];
      r.wrench_s(static_cast<Eigen::Index>(a + 3)) = ft.sample.torque_n_m[a];
    }
    r.wrench_fresh = ft.stamp.fresh;
    r.wrench_saturated = std::any_of(ft.sample.status.saturated.begin(), ft.sample.status.saturated.end(),
                                     [](bool s) { return s; });
    r.wrench_fault = ft.sample.status.sensor_fault || p.force_torque->state() == nodes::DeviceState::fault;

    // The newest complete scan (4 to P + 3 cycles old, tactile_proxy.hpp), or the last one held
    // past its period when the one due did not come.
    if (p.tactile->scans_completed() > 0) {
      const canopen::TactileScan& scan{p.tactile->reading().scan};
      for (std::size_t k{0}; k < scan.taxels.size(); ++k) r.tactile[k] = scan.taxels[k];
      r.tactile_valid = true;
    }
    r.tactile_held = p.tactile->scan_overdue();
    r.health = health(f);
  }
}

void BusHand::drain(std::size_t c, std::chrono::microseconds now) noexcept {
  can::Received r{};
  while (!channels_[c]->receive(r, std::chrono::nanoseconds{0})) {
    if (r.kind != can::Received::Kind::frame || r.own_message) continue;
    ++counters_.frames_received;
    masters_[c]->dispatch(r.frame, now);
  }
}

grasp_controller::HandRead BusHand::read(std::chrono::microseconds now, grasp_controller::ControllerInputs& inputs) noexcept {
  // What came after the last cycle's wait first (real time: a late TPDO): the device that sent it
  // is answering, so this cycle waits for it again instead of counting it silent.
  for (std::size_t c{0}; c < channels_.size(); ++c) drain(c, now);
  for (std::size_t c{0}; c < channels_.size(); ++c) masters_[c]->begin_cycle(now, *channels_[c]);
  grasp_controller::HandRead out{};
  out.complete = receive(now);
  fill_inputs(now, inputs);
  count_held(inputs);
  out.ready = true;
  for (const FingerProxies& p : fingers_) out.ready = out.ready && p.joint->reading().stamp.sync_counter != 0;
  // SYNC k brought these readings: the emulator's plant had stepped k times.
  out.sync = masters_[0]->counters().cycles;
  return out;
}

void BusHand::count_held(const grasp_controller::ControllerInputs& inputs) noexcept {
  constexpr auto operational = [](const nodes::DeviceProxy& p) { return p.state() == nodes::DeviceState::operational; };
  for (std::size_t f{0}; f < kFingers; ++f) {
    const FingerProxies& p{fingers_[f]};
    const grasp_controller::FingerReadings& r{inputs.fingers[f]};
    if (operational(*p.joint) && !r.joints_fresh) ++counters_.held_joint_readings;
    if (operational(*p.force_torque) && !r.wrench_fresh) ++counters_.held_force_readings;
    // One scan per period the last one is held past: in the cycle the next was due, and each
    // period after while none comes.
    const std::uint64_t since{p.tactile->cycles_since_scan()};
    if (operational(*p.tactile) && r.tactile_held && since % p.tactile->schedule().period_sync_cycles == 0)
      ++counters_.held_tactile_scans;
  }
}

void BusHand::write(std::chrono::microseconds now, const grasp_controller::CycleRecord* record) noexcept {
  for (std::size_t f{0}; f < kFingers && record != nullptr; ++f) {
    nodes::JointControllerProxy& joint{*fingers_[f].joint};
    const grasp_controller::FingerCommandOut& cmd{record->commands[f]};
    if (cmd.send) {
      if (cmd.mode == manipulation::CommandMode::position) {
        last_setpoint_[f] = to_array(cmd.position_rad);
        have_setpoint_[f] = true;
        joint.command_positions(last_setpoint_[f]);
      } else {
        joint.command_velocities(to_array(cmd.velocity_rad_s));
      }
    } else if (record->decision.command_finger[f] && !joint.reading().stamp.fresh && have_setpoint_[f] &&
               cmd.mode == manipulation::CommandMode::position) {
      // Feedback not fresh: the law skips the finger; the drive holds its set-point, which is
      // sent again so that its RPDO watchdog does not take a missed feedback frame for a stall.
      joint.command_positions(last_setpoint_[f]);
      ++counters_.held_setpoints;
    } else if (record->decision.phase == grasp_controller::Phase::bring_up &&
               joint.state() == nodes::DeviceState::operational) {
      // A drive enabled before the others: hold it where it is until the grasp starts.
      joint.command_positions(joint.reading().feedback.position_rad);
    }
  }
  for (std::size_t c{0}; c < channels_.size(); ++c) masters_[c]->end_cycle(now, *channels_[c]);
  std::uint64_t refused{0};
  for (const FingerProxies& p : fingers_) refused += p.joint->refused_commands();
  counters_.refused_commands = refused;
  ++counters_.cycles;
}

void BusHand::reset_devices() noexcept {
  for (std::size_t c{0}; c < channels_.size(); ++c)
    masters_[c]->send_nmt(canopen::NmtCommand::reset_node, 0, *channels_[c]);
}

namespace {

std::string hex(std::uint32_t value, int digits = 8) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%0*X", digits, value);
  return text;
}

std::string describe(const canopen::DeviceIdentity& id) {
  return "vendor " + hex(id.vendor_id) + ", product code " + hex(id.product_code) + ", revision " +
         hex(id.revision_number) + (id.serial_number != 0 ? ", serial " + hex(id.serial_number) : "");
}

std::array<std::uint8_t, 4> little_endian(std::uint32_t value) {
  return {static_cast<std::uint8_t>(value), static_cast<std::uint8_t>(value >> 8),
          static_cast<std::uint8_t>(value >> 16), static_cast<std::uint8_t>(value >> 24)};
}

}  // namespace

std::size_t BusHand::configure_devices(std::chrono::microseconds now) {
  std::size_t transfers{0};
  for (std::size_t d{0}; d < kDevices; ++d) {
    const nodes::DeviceProxy& proxy{device(d)};
    const std::size_t c{channel_of(d / 3)};
    nodes::SdoRequester requester{*channels_[c], config_.sdo_response_timeout, 8};
    requester.set_frame_observer([this, c, now](const can::Received& r) {
      if (r.kind == can::Received::Kind::frame && !r.own_message) masters_[c]->dispatch(r.frame, now);
    });
    const canopen::NodeId node{proxy.node()};
    const std::string who{"BusHand: node " + hex(node.value, 2) + " (finger " + std::to_string(d / 3) + " " +
                          canopen::to_string(proxy.profile()) + ")"};
    const auto fail = [&](const char* what, canopen::SdoMultiplexer m, const nodes::SdoResult& r) {
      throw std::runtime_error{who + ": " + what + " " + hex(m.index, 4) + ":" + std::to_string(m.sub_index) + ": " +
                               r.describe()};
    };
    const auto read_u32 = [&](canopen::SdoMultiplexer m) {
      std::array<std::uint8_t, 8> bytes{};
      const nodes::SdoResult r{requester.upload(node, m, bytes)};
      ++transfers;
      if (!r.ok()) fail("reading", m, r);
      if (r.length != 4) {
        throw std::runtime_error{who + ": " + hex(m.index, 4) + ":" + std::to_string(m.sub_index) + " has " +
                                 std::to_string(r.length) + " bytes, not the 4 of an UNSIGNED32"};
      }
      return std::uint32_t{bytes[0]} | (std::uint32_t{bytes[1]} << 8) | (std::uint32_t{bytes[2]} << 16) |
             (std::uint32_t{bytes[3]} << 24);
    };
    const auto write = [&](canopen::SdoMultiplexer m, std::uint32_t value, std::size_t size) {
      const std::array<std::uint8_t, 4> bytes{little_endian(value)};
      const nodes::SdoResult r{requester.download(node, m, std::span<const std::uint8_t>{bytes.data(), size})};
      ++transfers;
      if (!r.ok()) fail("writing", m, r);
    };

    // Who it is: the device type, then the identity.
    const std::uint32_t expected_type{canopen::device_type(proxy.profile())};
    const std::uint32_t type{read_u32({canopen::object::device_type, 0})};
    canopen::DeviceIdentity expected{config_.identities[d].value_or(canopen::default_identity(proxy.profile()))};
    canopen::DeviceIdentity found{.vendor_id = read_u32({canopen::object::identity, 1}),
                                  .product_code = read_u32({canopen::object::identity, 2}),
                                  .revision_number = read_u32({canopen::object::identity, 3})};
    if (expected.serial_number != 0) found.serial_number = read_u32({canopen::object::identity, 4});
    if (type != expected_type || found != expected) {
      throw std::runtime_error{who + " is not the device the configuration names: expected device type " +
                               hex(expected_type) + ", " + describe(expected) + "; found device type " + hex(type) +
                               ", " + describe(found)};
    }
    // How it is to behave on this bus.
    write({canopen::object::producer_heartbeat_time, 0}, static_cast<std::uint32_t>(config_.device_heartbeat_period.count()), 2);
    write({canopen::object::consumer_heartbeat_time, 1},
          (std::uint32_t{config_.master.master.value} << 16) |
              static_cast<std::uint32_t>(config_.master_heartbeat_consumer_time.count()),
          4);
    if (proxy.profile() == canopen::DeviceProfile::tactile_array) {
      write({canopen::object::scan_period, 0}, config_.tactile_period_sync_cycles, 2);
    }
  }
  return transfers;
}

void BusHand::stop() noexcept {
  for (std::size_t c{0}; c < channels_.size(); ++c) {
    masters_[c]->send_nmt(canopen::NmtCommand::stop_remote_node, 0, *channels_[c]);
    masters_[c]->send_nmt(canopen::NmtCommand::reset_node, 0, *channels_[c]);
  }
}

}  // namespace handrig::bus_hand
