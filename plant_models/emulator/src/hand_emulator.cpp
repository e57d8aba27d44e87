#include "handrig/emulator/hand_emulator.hpp"

#include "handrig/canopen/tactile.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <limits>

#include <stdexcept>
#include <string>

namespace handrig::emulator {

namespace {

constexpr std::size_t kFingers = hand_description::kFingers;

bool is_sync(const can::Frame& frame) noexcept {
  // Classic only: an FD frame at 0x080 is no SYNC to the nodes (wrong format), nor to the plant.
  return frame.id == canopen::kSyncCobId && !frame.extended && !frame.remote && !frame.fd;
}

double seconds(std::chrono::microseconds t) noexcept { return static_cast<double>(t.count()) * 1e-6; }

std::int64_t to_ns(const timespec& t) noexcept {
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + static_cast<std::int64_t>(t.tv_nsec);
}

timespec from_ns(std::int64_t ns) noexcept {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  t.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return t;
}

std::uint32_t to_ppm(double fraction) noexcept {
  return static_cast<std::uint32_t>(fraction * 1e6 + 0.5);
}

std::uint16_t default_emcy_code(DeviceKind kind) noexcept {
  switch (kind) {
    case DeviceKind::joint_controller: return canopen::emcy_code::motor_overcurrent;
    case DeviceKind::force_torque: return canopen::emcy_code::force_torque_gauge_fault;
    case DeviceKind::tactile: return canopen::emcy_code::tactile_taxel_fault;
  }
  return canopen::emcy_code::generic;
}

const EmulatorConfig& validated(const EmulatorConfig& config, std::size_t channel_count) {
  const std::size_t wanted = config.layout == ChannelLayout::one_bus ? 1 : kFingers;
  if (channel_count != wanted) {
    throw std::invalid_argument{"HandEmulator: layout " +
                                std::string{config.layout == ChannelLayout::one_bus ? "one_bus" : "bus_per_finger"} +
                                " needs " + std::to_string(wanted) + " channel(s), got " +
                                std::to_string(channel_count)};
  }
  if (!(config.plant.sync_period_s > 0.0)) throw std::invalid_argument{"HandEmulator: plant.sync_period_s must be > 0"};
  if (config.faults.size() > kMaxFaults) {
    throw std::invalid_argument{"HandEmulator: faults: at most " + std::to_string(kMaxFaults) + " entries"};
  }
  for (std::size_t i = 0; i < config.faults.size(); ++i) {
    if (const char* error = validate(config.faults[i])) {
      throw std::invalid_argument{"HandEmulator: faults[" + std::to_string(i) + "]: " + error};
    }
  }
  return config;
}

}  // namespace

hand_plant::HandPlantConfig default_emulated_plant() {
  hand_plant::HandPlantConfig c{};
  c.tactile.bits = 8;
  c.tactile.full_scale_pressure_pa = 255.0 * canopen::kTactilePressureKpaPerCount * 1e3;
  return c;
}

HandEmulator::HandEmulator(const EmulatorConfig& config, std::span<can::Channel* const> channels, EventSink* events)
    : config_{validated(config, channels.size())},
      events_{events},
      plant_{std::make_unique<hand_plant::HandPlant>(config.plant)},
      channels_{channels.begin(), channels.end()} {
  for (can::Channel* c : channels_) {
    if (c == nullptr) throw std::invalid_argument{"HandEmulator: null channel"};
  }
  // The initial state: object at rest, fingers on their sites (or at the given joints).
  const InitialState& init = config_.initial;
  if (init.use_joint_positions) {
    initial_joints_ = init.joint_positions_rad;
  } else {
    try {
      initial_joints_ = hand_description::solve_grasp(plant_->model(), init.object_position_m, config_.plant.world.object_radius_m,
                                          config_.plant.world.fingertip_radius_m, init.sites, init.depth_m);
    } catch (const std::exception& e) {
      throw std::runtime_error{std::string{"HandEmulator: initial.sites: "} + e.what()};
    }
  }
  contact_world::RigidBodyState object{};
  object.position_m = init.object_position_m;
  plant_->reset(object, initial_joints_);
  snapshot_ = plant_->state();
  published_ = snapshot_;

  const plant_sensors::TactileConfig& tactile = config_.plant.tactile;
  const double pascal_per_code =
      tactile.full_scale_pressure_pa / static_cast<double>((1U << static_cast<unsigned>(tactile.bits)) - 1U);

  const EmulatorNodeSettings& n = config_.nodes;
  auto node_config = [&](canopen::NodeId id) {
    nodes::NodeConfig c{.node = id,
                        .heartbeat_period = n.heartbeat_period,
                        .master_heartbeat_timeout = n.master_heartbeat_timeout,
                        .master = canopen::kMasterNode,
                        .sync_counter_overflow = n.sync_counter_overflow};
    for (const auto& [device, identity] : n.identities) {
      if (node_of(device) == id.value) c.identity = identity;
    }
    return c;
  };
  for (std::size_t f = 0; f < kFingers; ++f) {
    joint_bindings_[f] = std::make_unique<PlantJointBinding>(f, snapshot_, commands_.fingers[f], initial_joints_[f]);
    ft_bindings_[f] = std::make_unique<PlantForceTorqueBinding>(f, snapshot_);
    tactile_bindings_[f] = std::make_unique<PlantTactileBinding>(f, snapshot_, pascal_per_code);
    joint_nodes_[f] = std::make_unique<nodes::JointControllerNode>(
        nodes::JointControllerNodeConfig{.node = node_config(canopen::joint_controller_node(f)),
                                         .rpdo_timeout_cycles = n.rpdo_timeout_cycles,
                                         .following_error_window_rad = n.following_error_window_rad},
        *joint_bindings_[f]);
    ft_nodes_[f] = std::make_unique<nodes::ForceTorqueNode>(
        nodes::ForceTorqueNodeConfig{.node = node_config(canopen::force_torque_node(f))}, *ft_bindings_[f]);
    tactile_nodes_[f] = std::make_unique<nodes::TactileNode>(
        nodes::TactileNodeConfig{.node = node_config(canopen::tactile_node(f)),
                                 .schedule = {.period_sync_cycles = n.tactile_period_sync_cycles}},
        *tactile_bindings_[f]);
  }
  shared_commands_ = commands_;

  for (std::size_t c = 0; c < channels_.size(); ++c) {
    fault_channels_.push_back(
        std::make_unique<FaultChannel>(*channels_[c], config_.fault_seed + c, config_.held_frames_per_channel));
  }
  channel_nodes_.resize(channels_.size());
  syncs_per_channel_.resize(channels_.size(), 0);
  // Tactile arrays first, F/T sensors, then the joint controllers: on a bus without arbitration
  // (vcan, the in-process bus) a SYNC is then answered with the joint feedback last, so a
  // controller that waits for the joint feedback has every frame of the cycle.
  for (std::size_t f = 0; f < kFingers; ++f) channel_nodes_[channel_of(f)].push_back(tactile_nodes_[f].get());
  for (std::size_t f = 0; f < kFingers; ++f) channel_nodes_[channel_of(f)].push_back(ft_nodes_[f].get());
  for (std::size_t f = 0; f < kFingers; ++f) channel_nodes_[channel_of(f)].push_back(joint_nodes_[f].get());

  for (const FaultSpec& spec : config_.faults) {
    FaultSpec s = spec;
    if (s.start_cycle == 0) s.start_cycle = 1;
    schedule(s, std::chrono::microseconds{0});
  }
}

HandEmulator::~HandEmulator() { stop_real_time(); }

std::size_t HandEmulator::channel_of(std::size_t finger) const noexcept {
  return config_.layout == ChannelLayout::one_bus ? 0 : finger;
}

std::uint8_t HandEmulator::node_of(DeviceRef device) const noexcept {
  switch (device.kind) {
    case DeviceKind::joint_controller: return canopen::joint_controller_node(device.finger).value;
    case DeviceKind::force_torque: return canopen::force_torque_node(device.finger).value;
    case DeviceKind::tactile: return canopen::tactile_node(device.finger).value;
  }
  return 0;
}

EmulatorCounters HandEmulator::counters() const noexcept {
  EmulatorCounters c = counters_;
  c.real_time_steps = rt_steps_.load();
  c.overruns = rt_overruns_.load();
  c.worst_late_us = rt_worst_late_us_.load();
  c.plant_errors += rt_plant_errors_.load();
  return c;
}

// ---- the cycle ---------------------------------------------------------------------------------

void HandEmulator::step(std::chrono::microseconds now) noexcept {
  poll(now);
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    can::Received received{};
    while (!fault_channels_[c]->receive(received, std::chrono::nanoseconds{0})) {
      if (received.kind == can::Received::Kind::frame && !received.own_message) handle(c, received.frame, now);
    }
  }
  poll(now);
}

void HandEmulator::poll(std::chrono::microseconds now) noexcept {
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    for (nodes::DeviceNode* node : channel_nodes_[c]) node->poll(now, *fault_channels_[c]);
  }
}

std::chrono::microseconds HandEmulator::sync_period() const noexcept {
  return std::chrono::microseconds{static_cast<std::int64_t>(config_.plant.sync_period_s * 1e6 + 0.5)};
}

std::chrono::microseconds HandEmulator::lockstep_time(std::size_t channel, const can::Frame& frame) const noexcept {
  std::uint64_t cycle = counters_.cycles;
  if (channel < syncs_per_channel_.size() && is_sync(frame) && syncs_per_channel_[channel] + 1 > cycle) ++cycle;
  return sync_period() * static_cast<std::int64_t>(cycle);
}

void HandEmulator::handle(std::size_t channel, const can::Frame& frame, std::chrono::microseconds now) noexcept {
  if (channel >= channels_.size()) return;
  ++counters_.frames_handled;
  FaultChannel& out = *fault_channels_[channel];
  if (is_sync(frame)) {
    // A SYNC the nodes take as a cycle: no counter, or a counter within 1..N (anything else
    // they drop as malformed, and so does the plant).
    const bool valid = frame.len == 0 ||
                       (frame.len == 1 && frame.data[0] >= 1 && frame.data[0] <= config_.nodes.sync_counter_overflow);
    if (valid) {
      // With one bus per finger every bus brings its own SYNC k; the first of them starts cycle
      // k (a lockstep controller sends SYNC k only after every TPDO of k-1 arrived, so by then
      // every drive has applied its command for the step).
      if (++syncs_per_channel_[channel] > counters_.cycles) begin_cycle(now);
      out.on_sync(syncs_per_channel_[channel]);
    }
  }
  for (nodes::DeviceNode* node : channel_nodes_[channel]) node->handle(frame, now, out);
  for (nodes::DeviceNode* node : channel_nodes_[channel]) node->poll(now, out);
  if (config_.time_mode == TimeMode::real_time) publish_commands();
}

void HandEmulator::begin_cycle(std::chrono::microseconds now) noexcept {
  ++counters_.cycles;
  if (counters_.cycles == 1) {
    log(EventKind::started, now, nullptr);
    rt_first_sync_.store(true);  // real time: the plant's clock starts now
  }
  if (config_.time_mode == TimeMode::lockstep) {
    if (plant_->step(commands_) != hand_plant::PlantStatus::ok) {
      ++counters_.plant_errors;
      if (counters_.plant_errors == 1) log(EventKind::plant_error, now, nullptr, "HandPlant::step failed");
      for (auto& b : joint_bindings_) b->set_plant_failed(true);
    }
    snapshot_ = plant_->state();
  } else {
    {
      const std::lock_guard lock{shared_mutex_};
      snapshot_ = published_;
    }
    // Report overruns the plant's thread saw since the last SYNC (the first 1000 each).
    const std::uint64_t overruns = rt_overruns_.load();
    if (overruns > overruns_logged_) {
      if (overruns_logged_ < 1000) {
        log(EventKind::overrun, now, nullptr, nullptr, rt_last_late_us_.load());
      }
      overruns_logged_ = overruns;
    }
    if (rt_plant_errors_.load() != 0) {
      for (auto& b : joint_bindings_) b->set_plant_failed(true);
    }
  }
  advance_faults(now);
}

// ---- faults ------------------------------------------------------------------------------------

void HandEmulator::log(EventKind kind, std::chrono::microseconds now, const FaultSpec* spec, const char* detail,
                       std::int64_t late_us) noexcept {
  if (events_ == nullptr) return;
  Event e{.kind = kind, .time_s = seconds(now), .cycle = counters_.cycles, .late_us = late_us, .detail = detail};
  if (spec != nullptr) {
    e.has_fault = true;
    e.device = spec->device;
    e.fault = spec->kind;
  }
  events_->on_event(e);
}

bool HandEmulator::schedule(const FaultSpec& spec, std::chrono::microseconds now) noexcept {
  if (const char* error = validate(spec)) {
    ++counters_.faults_rejected;
    log(EventKind::fault_rejected, now, &spec, error);
    return false;
  }
  for (FaultSlot& slot : faults_) {
    if (slot.state != SlotState::empty) continue;
    slot = FaultSlot{};
    slot.state = SlotState::scheduled;
    slot.spec = spec;
    if (slot.spec.start_cycle <= counters_.cycles) slot.spec.start_cycle = counters_.cycles + 1;
    return true;
  }
  ++counters_.faults_rejected;
  log(EventKind::fault_rejected, now, &spec, "fault table full");
  return false;
}

bool HandEmulator::inject(const FaultSpec& spec, std::chrono::microseconds now) noexcept { return schedule(spec, now); }

std::size_t HandEmulator::clear(DeviceRef device, const FaultKind* kind, std::chrono::microseconds now) noexcept {
  std::size_t ended = 0;
  for (FaultSlot& slot : faults_) {
    if (slot.state == SlotState::empty || !(slot.spec.device == device)) continue;
    if (kind != nullptr && slot.spec.kind != *kind) continue;
    if (slot.state == SlotState::active) {
      ++counters_.faults_ended;
      log(EventKind::fault_end, now, &slot.spec, "cleared");
      ++ended;
    }
    slot.state = SlotState::empty;
  }
  apply_faults();
  return ended;
}

std::size_t HandEmulator::clear_all(std::chrono::microseconds now) noexcept {
  std::size_t ended = 0;
  for (FaultSlot& slot : faults_) {
    if (slot.state == SlotState::active) {
      ++counters_.faults_ended;
      log(EventKind::fault_end, now, &slot.spec, "cleared");
      ++ended;
    }
    slot.state = SlotState::empty;
  }
  apply_faults();
  return ended;
}

bool HandEmulator::apply(const FaultCommand& command, std::chrono::microseconds now) noexcept {
  switch (command.kind) {
    case CommandKind::none: return true;
    case CommandKind::fault: return inject(command.spec, now);
    case CommandKind::clear_device:
      clear(command.spec.device, command.has_kind ? &command.spec.kind : nullptr, now);
      return true;
    case CommandKind::clear_all: clear_all(now); return true;
  }
  return false;
}

std::size_t HandEmulator::faults_pending() const noexcept {
  std::size_t n = 0;
  for (const FaultSlot& s : faults_) n += s.state != SlotState::empty ? 1U : 0U;
  return n;
}

std::size_t HandEmulator::faults_active() const noexcept {
  std::size_t n = 0;
  for (const FaultSlot& s : faults_) n += s.state == SlotState::active ? 1U : 0U;
  return n;
}

void HandEmulator::activate(FaultSlot& slot) noexcept {
  const std::size_t f = slot.spec.device.finger;
  // What a fault freezes is what the device reads at its start.
  slot.captured = ft_bindings_[f]->plant_reading();
  tactile_bindings_[f]->plant_image(slot.captured_image);
  slot.captured_joints = {};
  const hand_plant::FingerState& finger = snapshot_.fingers[f];
  for (std::size_t j = 0; j < canopen::kJointsPerFinger; ++j) {
    slot.captured_joints[j] = finger.position_rad(static_cast<int>(j));
  }
  slot.state = SlotState::active;
}

void HandEmulator::advance_faults(std::chrono::microseconds now) noexcept {
  bool changed = false;
  const std::uint64_t cycle = counters_.cycles;
  for (FaultSlot& slot : faults_) {
    if (slot.state == SlotState::scheduled && cycle >= slot.spec.start_cycle) {
      activate(slot);
      ++counters_.faults_started;
      log(EventKind::fault_start, now, &slot.spec);
      changed = true;
    }
    if (slot.state == SlotState::active && slot.spec.duration_cycles != 0 &&
        cycle >= slot.spec.start_cycle + slot.spec.duration_cycles) {
      slot.state = SlotState::empty;
      ++counters_.faults_ended;
      log(EventKind::fault_end, now, &slot.spec);
      changed = true;
    }
  }
  if (changed) apply_faults();
}

void HandEmulator::apply_faults() noexcept {
  // Recomputed from every active fault, in table order (a later one of the same kind on the same
  // device overrides an earlier one's parameters); an ended fault thereby leaves no trace.
  std::array<FrameFaults, 128> frame{};
  std::array<JointBindingFaults, kFingers> joint{};
  std::array<ForceTorqueBindingFaults, kFingers> ft{};
  std::array<TactileBindingFaults, kFingers> tactile{};
  for (const FaultSlot& slot : faults_) {
    if (slot.state != SlotState::active) continue;
    const FaultSpec& s = slot.spec;
    const std::size_t f = s.device.finger;
    FrameFaults& ff = frame[node_of(s.device)];
    const std::uint16_t code = s.emcy_code != 0 ? s.emcy_code : default_emcy_code(s.device.kind);
    switch (s.kind) {
      case FaultKind::silent: ff.silent = true; break;
      case FaultKind::late: ff.late_cycles = s.late_cycles; break;
      case FaultKind::drop: ff.drop_ppm = to_ppm(s.fraction); break;
      case FaultKind::duplicate: ff.duplicate_ppm = to_ppm(s.fraction); break;
      case FaultKind::corrupt:
        ff.corrupt_ppm = to_ppm(s.fraction);
        ff.corrupt_mode = s.corrupt_mode;
        break;
      case FaultKind::babble:
        ff.babble_frames_per_cycle = s.babble_frames_per_cycle;
        ff.babble_id = s.babble_id;
        break;
      case FaultKind::emcy:
        if (s.device.kind == DeviceKind::joint_controller) joint[f].emcy_code = code;
        if (s.device.kind == DeviceKind::force_torque) ft[f].emcy_code = code;
        if (s.device.kind == DeviceKind::tactile) tactile[f].emcy_code = code;
        break;
      case FaultKind::stuck:
        if (s.device.kind == DeviceKind::force_torque) {
          for (std::size_t a = 0; a < 6; ++a) {
            if (s.axis >= 0 && static_cast<std::size_t>(s.axis) != a) continue;
            ft[f].stuck[a] = true;
            ft[f].stuck_value[a] = s.values_given ? s.values[a] : slot.captured[a];
          }
        } else if (s.device.kind == DeviceKind::tactile) {
          tactile[f].stuck = true;
          if (s.values_given) {
            const double v = s.values[0] < 0.0 ? 0.0 : (s.values[0] > 255.0 ? 255.0 : s.values[0]);
            tactile[f].stuck_image.fill(static_cast<std::uint8_t>(v + 0.5));
          } else {
            tactile[f].stuck_image = slot.captured_image;
          }
        }
        break;
      case FaultKind::saturate:
        if (s.device.kind == DeviceKind::force_torque) {
          for (std::size_t a = 0; a < 6; ++a) {
            if (s.axis < 0 || static_cast<std::size_t>(s.axis) == a) ft[f].saturated[a] = true;
          }
        } else if (s.device.kind == DeviceKind::tactile) {
          tactile[f].saturated = true;
        }
        break;
      case FaultKind::bias:
        if (s.device.kind == DeviceKind::force_torque) {
          for (std::size_t a = 0; a < 6; ++a) ft[f].bias[a] += s.values[a];
        } else if (s.device.kind == DeviceKind::tactile) {
          tactile[f].bias_counts += static_cast<int>(s.values[0] >= 0.0 ? s.values[0] + 0.5 : s.values[0] - 0.5);
        }
        break;
      case FaultKind::stop_following: {
        const auto j = static_cast<std::size_t>(s.joint);
        joint[f].frozen[j] = true;
        joint[f].frozen_at_rad[j] = slot.captured_joints[j];
        break;
      }
    }
  }
  for (std::size_t c = 0; c < fault_channels_.size(); ++c) fault_channels_[c]->clear_all();
  for (std::size_t f = 0; f < kFingers; ++f) {
    FaultChannel& out = *fault_channels_[channel_of(f)];
    for (DeviceKind kind : {DeviceKind::joint_controller, DeviceKind::force_torque, DeviceKind::tactile}) {
      const std::uint8_t node = node_of({.kind = kind, .finger = static_cast<std::uint8_t>(f)});
      out.set(node, frame[node]);
    }
    joint_bindings_[f]->set_faults(joint[f]);
    ft_bindings_[f]->set_faults(ft[f]);
    tactile_bindings_[f]->set_faults(tactile[f]);
  }
  if (config_.time_mode == TimeMode::real_time) publish_commands();
}

// ---- real time -----------------------------------------------------------------------------------

void HandEmulator::publish_commands() noexcept {
  const std::lock_guard lock{shared_mutex_};
  shared_commands_ = commands_;
}

bool HandEmulator::start_real_time(int fifo_priority) {
  if (config_.time_mode != TimeMode::real_time) throw std::logic_error{"HandEmulator: start_real_time in lockstep mode"};
  if (running_.exchange(true)) throw std::logic_error{"HandEmulator: real time already started"};
  publish_commands();
  rt_wake_.bins.assign(kWakeLatenessBins + 1, 0);  // set-up: the loop only counts
  rt_fifo_priority_ = fifo_priority;
  plant_thread_ = std::thread{[this] { real_time_loop(); }};
  // The thread says whether it got its class before it steps (so the answer is the caller's now).
  while (rt_got_fifo_.load() < 0) std::this_thread::yield();
  return rt_got_fifo_.load() == 1;
}

double HandEmulator::WakeLateness::percentile_us(double p) const noexcept {
  if (count == 0) return std::numeric_limits<double>::quiet_NaN();
  const auto rank = static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(count)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < bins.size(); ++b) {
    seen += bins[b];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return static_cast<double>(b);
  }
  return max_us;
}

void HandEmulator::stop_real_time() noexcept {
  running_.store(false);
  if (plant_thread_.joinable()) plant_thread_.join();
}

void HandEmulator::real_time_loop() noexcept {
  // The default timer slack (50 us for SCHED_OTHER) would make each absolute-deadline sleep up
  // to 50 us late: ask for the timer as set.
  (void)prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  int got_fifo = 0;
  if (rt_fifo_priority_ > 0) {
    const sched_param param{.sched_priority = rt_fifo_priority_};
    got_fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0 ? 1 : 0;
  }
  rt_got_fifo_.store(got_fifo);
  const auto period_ns = static_cast<std::int64_t>(config_.plant.sync_period_s * 1e9 + 0.5);
  // The plant's time starts with the controller's first SYNC, as in lockstep: the devices may
  // be up long before the controller (a process started later, a machine slow to boot), and a
  // plant stepping meanwhile would drop the object out of a hand whose drives nobody has
  // enabled yet.
  while (running_.load(std::memory_order_relaxed) && !rt_first_sync_.load()) {
    const timespec idle = from_ns(period_ns);
    nanosleep(&idle, nullptr);
  }
  hand_plant::HandCommand command{};
  timespec now_ts{};
  clock_gettime(CLOCK_MONOTONIC, &now_ts);
  std::int64_t deadline = to_ns(now_ts);
  while (running_.load(std::memory_order_relaxed)) {
    // Absolute deadlines: a late wake-up does not shift the ones after it.
    deadline += period_ns;
    const timespec wake = from_ns(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
    }
    clock_gettime(CLOCK_MONOTONIC, &now_ts);
    const std::int64_t wake_late_ns = std::max<std::int64_t>(0, to_ns(now_ts) - deadline);
    ++rt_wake_.count;
    rt_wake_.max_us = std::max(rt_wake_.max_us, static_cast<double>(wake_late_ns) * 1e-3);
    ++rt_wake_.bins[std::min<std::size_t>(static_cast<std::size_t>(wake_late_ns / 1000), kWakeLatenessBins)];
    {
      const std::lock_guard lock{shared_mutex_};
      command = shared_commands_;
    }
    const bool ok = plant_->step(command) == hand_plant::PlantStatus::ok;
    {
      const std::lock_guard lock{shared_mutex_};
      published_ = plant_->state();
    }
    if (!ok) rt_plant_errors_.fetch_add(1);
    rt_steps_.fetch_add(1);
    clock_gettime(CLOCK_MONOTONIC, &now_ts);
    // The step of this period must be done by the next deadline, when the next one is due.
    const std::int64_t late_ns = to_ns(now_ts) - (deadline + period_ns);
    if (late_ns > 0) {
      rt_overruns_.fetch_add(1);
      const std::int64_t late_us = late_ns / 1000;
      rt_last_late_us_.store(late_us);
      if (late_us > rt_worst_late_us_.load()) rt_worst_late_us_.store(late_us);
      // Far behind (a stall): start afresh from now rather than stepping in a burst.
      if (late_ns > 10 * period_ns) deadline = to_ns(now_ts);
    }
  }
}

}  // namespace handrig::emulator
