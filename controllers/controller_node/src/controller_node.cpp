#include "handrig/controller_node/controller_node.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/tactile.hpp"

namespace handrig::controller_node {
namespace {

using namespace std::chrono_literals;

constexpr std::size_t kJoint{0};
constexpr std::size_t kForceTorque{1};
constexpr std::size_t kTactile{2};

constexpr std::size_t device_index(std::size_t finger, std::size_t kind) noexcept { return 3 * finger + kind; }

control::GraspControllerConfig bus_controller_config(const ControllerNodeConfig& config) {
  if (config.period.count() <= 0) throw std::invalid_argument{"ControllerNodeConfig.period must be > 0"};
  if (config.tactile_period_sync_cycles < canopen::kTactileFramesPerScan)
    throw std::invalid_argument{"ControllerNodeConfig.tactile_period_sync_cycles must be >= 5"};
  control::GraspControllerConfig c{config.controller};
  // The bus carries 8-bit taxel codes of kTactilePressureKpaPerCount (docs/protocol.md). This
  // layer may not link rig/, so it takes the bus's scale from drivers/canopen, the same constant
  // rig_resolve::bus_tactile_scale() gives the in-process run: the scale's one definition.
  c.manipulation.tactile.pascal_per_count = canopen::kTactilePressureKpaPerCount * 1e3;
  c.manipulation.joints.cycle_s = static_cast<double>(config.period.count()) * 1e-6;
  return c;
}

nodes::JointArray to_array(const control::FingerJoints& q) noexcept {
  nodes::JointArray out{};
  for (std::size_t j{0}; j < out.size(); ++j) out[j] = q(static_cast<Eigen::Index>(j));
  return out;
}

}  // namespace

ControllerNode::ControllerNode(const ControllerNodeConfig& config, std::span<can::Channel* const> channels,
                               nodes::DiagnosticSink* diagnostics)
    : config_{config}, channels_{channels.begin(), channels.end()} {
  const std::size_t wanted{config.layout == BusLayout::one_bus ? 1U : kFingers};
  if (channels_.size() != wanted) {
    throw std::invalid_argument{"ControllerNode: the layout needs " + std::to_string(wanted) + " channel(s), got " +
                                std::to_string(channels_.size())};
  }
  for (const can::Channel* c : channels_) {
    if (c == nullptr) throw std::invalid_argument{"ControllerNode: null channel"};
  }
  controller_ = std::make_unique<control::GraspController>(bus_controller_config(config));
  channel_proxies_.resize(channels_.size());
  for (std::size_t f{0}; f < kFingers; ++f) {
    const auto proxy_config = [&](canopen::NodeId node) {
      return nodes::ProxyConfig{.node = node, .heartbeat_timeout = config.heartbeat_timeout, .diagnostics = diagnostics};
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
  for (std::size_t f{0}; f < kFingers; ++f) {
    inputs_.fingers[f].q_rad.setZero();
    inputs_.fingers[f].tactile.fill(0);
  }
}

ControllerNode::~ControllerNode() = default;

std::size_t ControllerNode::channel_of(std::size_t finger) const noexcept {
  return config_.layout == BusLayout::one_bus ? 0U : finger;
}

double ControllerNode::time_s(std::chrono::microseconds now) const noexcept {
  return static_cast<double>((now - started_at_).count()) * 1e-6;
}

const nodes::DeviceProxy& ControllerNode::proxy(std::size_t device) const noexcept {
  const FingerProxies& p{fingers_[device / 3]};
  switch (device % 3) {
    case kJoint: return *p.joint;
    case kForceTorque: return *p.force_torque;
    default: return *p.tactile;
  }
}

control::FingerHealth ControllerNode::health(std::size_t f) const noexcept {
  control::FingerHealth h{};
  h.operational = true;
  for (std::size_t d{0}; d < 3; ++d) {
    const nodes::DeviceState s{proxy(device_index(f, d)).state()};
    h.operational = h.operational && s == nodes::DeviceState::operational;
    h.lost = h.lost || s == nodes::DeviceState::lost;
    h.faulted = h.faulted || s == nodes::DeviceState::fault;
  }
  return h;
}

void ControllerNode::start(std::chrono::microseconds now) noexcept {
  started_at_ = now;
  for (auto& m : masters_) m->bring_up_all();
  for (FingerProxies& p : fingers_) p.joint->enable();
  answering_.fill(true);
}

void ControllerNode::poll(std::chrono::microseconds now) noexcept {
  for (std::size_t c{0}; c < channels_.size(); ++c) masters_[c]->receive(now, *channels_[c]);
}

bool ControllerNode::expected(std::size_t device) const noexcept { return expected_now_[device]; }

bool ControllerNode::arrived(std::size_t device) const noexcept {
  const FingerProxies& p{fingers_[device / 3]};
  switch (device % 3) {
    case kJoint: return p.joint->reading().stamp.fresh;
    case kForceTorque: return p.force_torque->reading().stamp.fresh;
    default: return seen_this_cycle_[device];
  }
}

void ControllerNode::begin_cycle(std::chrono::microseconds now) noexcept {
  ++cycle_;
  for (std::size_t c{0}; c < channels_.size(); ++c) masters_[c]->begin_cycle(now, *channels_[c]);
  seen_this_cycle_.fill(false);
  for (std::size_t d{0}; d < kDevices; ++d) {
    const nodes::DeviceProxy& p{proxy(d)};
    const nodes::DeviceState s{p.state()};
    const bool alive{s != nodes::DeviceState::lost && s != nodes::DeviceState::unconfigured};
    if (d % 3 == kTactile) {
      expected_now_[d] = alive && tactile_due_cycle_[d / 3] == cycle_;
    } else {
      expected_now_[d] = alive && answering_[d] && p.nmt_state() != canopen::NmtState::stopped;
    }
  }
}

void ControllerNode::note_frame(const can::Frame& frame) noexcept {
  ++counters_.frames_received;
  if (frame.extended || frame.remote) return;
  if ((frame.id & canopen::kFunctionCodeMask) != static_cast<std::uint32_t>(canopen::FunctionCode::tpdo1)) return;
  const std::uint32_t node{frame.id & canopen::kNodeIdMask};
  for (std::size_t f{0}; f < kFingers; ++f) {
    for (std::size_t d{0}; d < 3; ++d) {
      if (proxy(device_index(f, d)).node().value != node) continue;
      const std::size_t device{device_index(f, d)};
      seen_this_cycle_[device] = true;
      answering_[device] = true;
      if (d == kTactile && frame.len > 0) {
        // Frame i of a scan answers the i-th SYNC after the scan's; frame 4 is followed by the
        // next scan's frame 0 at the scan period (docs/protocol.md "The scan protocol").
        const std::uint8_t index{frame.data[0]};
        if (index + 1U < canopen::kTactileFramesPerScan) {
          tactile_due_cycle_[f] = cycle_ + 1;
        } else {
          tactile_due_cycle_[f] = cycle_ + config_.tactile_period_sync_cycles - (canopen::kTactileFramesPerScan - 1);
        }
      }
      return;
    }
  }
}

bool ControllerNode::channel_complete(std::size_t channel) const noexcept {
  for (std::size_t f{0}; f < kFingers; ++f) {
    if (channel_of(f) != channel) continue;
    for (std::size_t d{0}; d < 3; ++d) {
      const std::size_t device{device_index(f, d)};
      if (expected(device) && !arrived(device)) return false;
    }
  }
  return true;
}

bool ControllerNode::receive(std::chrono::microseconds now, std::chrono::nanoseconds wait) noexcept {
  const auto deadline{std::chrono::steady_clock::now() + wait};
  bool complete{true};
  for (std::size_t c{0}; c < channels_.size(); ++c) {
    can::Channel& channel{*channels_[c]};
    can::Received r{};
    // Wait on the channel (poll with a time-out) until this SYNC's TPDOs are in.
    while (!channel_complete(c)) {
      const auto left{std::max(std::chrono::nanoseconds{0},
                               std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now()))};
      const std::error_code error{channel.receive(r, left)};
      if (error) {
        if (error != std::errc::timed_out) ++counters_.receive_errors;
        break;
      }
      if (r.kind != can::Received::Kind::frame || r.own_message) continue;
      note_frame(r.frame);
      masters_[c]->dispatch(r.frame, now);
    }
    complete = complete && channel_complete(c);
    // Whatever else is pending (heartbeats, EMCY), without waiting.
    while (!channel.receive(r, std::chrono::nanoseconds{0})) {
      if (r.kind != can::Received::Kind::frame || r.own_message) continue;
      note_frame(r.frame);
      masters_[c]->dispatch(r.frame, now);
    }
    masters_[c]->poll(now);
  }
  // A device that missed its expected frame is not waited for until it sends again.
  for (std::size_t d{0}; d < kDevices; ++d) {
    if (!expected(d) || arrived(d)) continue;
    if (d % 3 == kTactile) {
      tactile_due_cycle_[d / 3] = 0;
    } else if (!seen_this_cycle_[d]) {
      answering_[d] = false;
    }
  }
  if (!complete) ++counters_.incomplete_cycles;
  return complete;
}

const control::CycleRecord& ControllerNode::compute(std::chrono::microseconds now) noexcept {
  inputs_.time_s = time_s(now);
  bool all_joints_seen{true};
  for (std::size_t f{0}; f < kFingers; ++f) {
    const FingerProxies& p{fingers_[f]};
    control::FingerReadings& r{inputs_.fingers[f]};
    const nodes::JointReading& joint{p.joint->reading()};
    all_joints_seen = all_joints_seen && joint.stamp.sync_counter != 0;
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

    // The newest complete scan (4 to P + 3 cycles old, tactile_proxy.hpp).
    if (p.tactile->scans_completed() > 0) {
      const canopen::TactileScan& scan{p.tactile->reading().scan};
      for (std::size_t k{0}; k < scan.taxels.size(); ++k) r.tactile[k] = scan.taxels[k];
      r.tactile_valid = true;
    }
    r.health = health(f);
  }

  if (all_joints_seen) {
    record_ = &controller_->step(inputs_);
  } else {
    // No joint feedback yet: the controller's first cycle needs the measured joints (its
    // set-points start there), so it does not run; nothing is commanded.
    record_ = nullptr;
  }

  for (std::size_t f{0}; f < kFingers; ++f) {
    nodes::JointControllerProxy& joint{*fingers_[f].joint};
    if (record_ == nullptr) continue;
    const control::FingerCommandOut& cmd{record_->commands[f]};
    if (cmd.send) {
      if (cmd.mode == manip::CommandMode::Position) {
        last_setpoint_[f] = to_array(cmd.position_rad);
        have_setpoint_[f] = true;
        joint.command_positions(last_setpoint_[f]);
      } else {
        joint.command_velocities(to_array(cmd.velocity_rad_s));
      }
    } else if (record_->decision.command_finger[f] && !inputs_.fingers[f].joints_fresh && have_setpoint_[f] &&
               cmd.mode == manip::CommandMode::Position) {
      // Feedback not fresh: the law skips the finger; the drive holds its set-point, which is
      // sent again so that its RPDO watchdog does not take a missed feedback frame for a stall.
      joint.command_positions(last_setpoint_[f]);
      ++counters_.held_setpoints;
    } else if (record_->decision.phase == control::Phase::bring_up &&
               joint.state() == nodes::DeviceState::operational) {
      // A drive enabled before the others: hold it where it is until the grasp starts.
      joint.command_positions(joint.reading().feedback.position_rad);
    }
  }
  return record_ != nullptr ? *record_ : idle_record_;
}

void ControllerNode::end_cycle(std::chrono::microseconds now) noexcept {
  for (std::size_t c{0}; c < channels_.size(); ++c) masters_[c]->end_cycle(now, *channels_[c]);
  std::uint64_t refused{0};
  for (const FingerProxies& p : fingers_) refused += p.joint->refused_commands();
  counters_.refused_commands = refused;
  ++counters_.cycles;
}

const control::CycleRecord& ControllerNode::cycle(std::chrono::microseconds now, std::chrono::nanoseconds wait) noexcept {
  begin_cycle(now);
  (void)receive(now, wait);
  const control::CycleRecord& rec{compute(now)};
  end_cycle(now);
  return rec;
}

void ControllerNode::reset_devices() noexcept {
  for (std::size_t c{0}; c < channels_.size(); ++c)
    masters_[c]->send_nmt(canopen::NmtCommand::reset_node, 0, *channels_[c]);
}

void ControllerNode::stop(bool reset) noexcept {
  for (std::size_t c{0}; c < channels_.size(); ++c) {
    masters_[c]->send_nmt(canopen::NmtCommand::stop_remote_node, 0, *channels_[c]);
    if (reset) masters_[c]->send_nmt(canopen::NmtCommand::reset_node, 0, *channels_[c]);
  }
}

}  // namespace handrig::controller_node
