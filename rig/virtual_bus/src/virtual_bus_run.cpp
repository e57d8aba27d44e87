#include "handrig/rig_virtual_bus/virtual_bus_run.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "command_deliveries.hpp"
#include "handrig/rig_emulate/emulate_config.hpp"
#include "handrig/rig_resolve/resolve.hpp"

namespace handrig::rig_virtual_bus {

using namespace std::chrono_literals;

namespace {
/// The bus's epoch: the loop's time zero is 1 s on the bus clock, so that no time is 0 (a
/// proxy's "never") and the emulator's and the controller's times agree.
constexpr std::int64_t kStartNs = 1'000'000'000;
}  // namespace

VirtualBusRunConfig virtual_bus_config(const rig_experiment::ManipulationExperiment& e) {
  // Interface names only name the emulator's channels here (the in-process bus has none).
  const std::vector<std::string> interfaces = e.bus_layout == "bus_per_finger"
                                                  ? std::vector<std::string>{"virtual0", "virtual1", "virtual2"}
                                                  : std::vector<std::string>{"virtual0"};
  const rig_emulate::EmulateConfig emulate = rig_emulate::parse_emulate_config(
      rig_resolve::emulator_yaml(rig_resolve::emulator_description(e, interfaces, true)), "emulator.yaml");
  VirtualBusRunConfig config;
  config.control = rig_control::control_config(e);
  config.emulator = emulate.emulator;
  if (e.bus_wire) config.wire = can::WireBitrates{.nominal_bit_per_s = e.bus_wire->nominal_bit_per_s,
                                                  .data_bit_per_s = e.bus_wire->data_bit_per_s};
  return config;
}

bool readings_fresh(const bus_hand::BusHand& hand) noexcept {
  for (std::size_t f = 0; f < bus_hand::kFingers; ++f) {
    if (!hand.finger(f).joint->reading().stamp.fresh || !hand.finger(f).force_torque->reading().stamp.fresh) return false;
  }
  return true;
}

/// The controller's end of a bus: a receive that finds nothing runs the buses on (the next
/// delivery on any of them, the emulator answering it) and looks again, until something came
/// for it or nothing is on its way anywhere (then: timed out, as a socket's wait ending).
class VirtualBusRun::PumpedChannel final : public can::Channel {
 public:
  PumpedChannel(can::VirtualBus& bus, std::string name, VirtualBusRun& run) : channel_{bus, std::move(name)}, run_{run} {}
  std::error_code send(const can::Frame& frame) noexcept override { return channel_.send(frame); }
  std::error_code receive(can::Received& out, std::chrono::nanoseconds /*timeout*/) noexcept override {
    std::error_code e = channel_.receive(out, 0ns);
    while (e && run_.pump_one()) e = channel_.receive(out, 0ns);
    return e;
  }
  [[nodiscard]] std::string_view name() const noexcept override { return channel_.name(); }
  [[nodiscard]] const can::ChannelCounters& counters() const noexcept override { return channel_.counters(); }
  [[nodiscard]] const can::VirtualChannel& inner() const noexcept { return channel_; }

 private:
  can::VirtualChannel channel_;
  VirtualBusRun& run_;
};

/// The bus hand as the loop drives it, with the moments its read and write end noted on the
/// bus's clock.
class VirtualBusRun::TimedHand final : public grasp_controller::HandInterface {
 public:
  TimedHand(bus_hand::BusHand& hand, VirtualBusRun& run) : hand_{hand}, run_{run} {}
  void start(std::chrono::microseconds now) noexcept override { hand_.start(now); }
  grasp_controller::HandRead read(std::chrono::microseconds now, grasp_controller::ControllerInputs& inputs) noexcept override {
    const grasp_controller::HandRead r = hand_.read(now, inputs);
    run_.note_read_done();
    return r;
  }
  void write(std::chrono::microseconds now, const grasp_controller::CycleRecord* record) noexcept override {
    hand_.write(now, record);
    run_.note_write_done();
  }
  void stop() noexcept override { hand_.stop(); }

 private:
  bus_hand::BusHand& hand_;
  VirtualBusRun& run_;
};

VirtualBusRun::VirtualBusRun(const VirtualBusRunConfig& config)
    : config_{config},
      period_{config.control.hand.period},
      start_ns_{kStartNs},
      charts_{rig_loop::TruthCharts::of(config.emulator.plant)} {
  const std::size_t channels = config.control.hand.layout == bus_hand::BusLayout::one_bus ? 1 : 3;
  const bool emulator_one_bus = config.emulator.layout == emulator::ChannelLayout::one_bus;
  if (emulator_one_bus != (channels == 1)) {
    throw std::invalid_argument("VirtualBusRun: the controller's bus layout and the emulator's differ");
  }
  if (period_.count() <= 0) throw std::invalid_argument("VirtualBusRun: control.hand.period must be > 0");
  for (std::size_t c = 0; c < channels; ++c) {
    buses_.push_back(std::make_unique<can::VirtualBus>(can::VirtualBusConfig{
        .transmit_queue_capacity = config.transmit_queue_capacity, .seed = 1 + c, .start_time_ns = start_ns_, .wire = config.wire}));
    controller_channels_.push_back(std::make_unique<PumpedChannel>(*buses_[c], "controller" + std::to_string(c), *this));
    controller_inner_.push_back(&controller_channels_.back()->inner());
    emulator_channels_.push_back(std::make_unique<can::VirtualChannel>(*buses_[c], "emulator" + std::to_string(c)));
  }
  std::vector<can::Channel*> ctl;
  std::vector<can::Channel*> emu;
  for (auto& c : controller_channels_) ctl.push_back(c.get());
  for (auto& c : emulator_channels_) emu.push_back(c.get());
  emulator_ = std::make_unique<emulator::HandEmulator>(config.emulator, emu);
  bus_hand::BusHandConfig hand_config = config.control.hand;
  hand_config.receive_wait = 0ns;  // the pumped channel waits on the bus's clock, not the wall's
  bus_hand_ = std::make_unique<bus_hand::BusHand>(hand_config, ctl);
  hand_ = bus_hand_.get();
  hand_timed_ = std::make_unique<TimedHand>(*bus_hand_, *this);
  controller_ = std::make_unique<grasp_controller::GraspController>(config.control.controller);
  const double period_s = static_cast<double>(period_.count()) * 1e-6;
  const auto planned = static_cast<std::uint64_t>(config.control.max_duration_s / period_s) + 2;
  loop_ = std::make_unique<rig_loop::ControlLoop>(
      rig_loop::ControlLoopConfig{.end = {.period_s = period_s,
                                          .max_duration_s = config.control.max_duration_s,
                                          .run_on_after_fault_s = config.control.run_on_after_fault_s},
                                  .planned_cycles = planned},
      *hand_timed_, *controller_, rig_loop::LoopRecord{}, this);
  timings_.reserve(planned);
  command_targets_.reserve(planned);
  // Power on: the devices' boot-up messages reach the controller, then the bring-up starts.
  cycle_due_ns_ = start_ns_;
  emulator_->step(loop_time(start_ns_));
  while (pump_one()) {
  }
  bus_hand_->poll(loop_time(start_ns_));
  // The devices' boot-up by SDO, on the bus's clock (the pumped channel runs the emulator).
  bus_hand_->configure_devices(loop_time(now_ns()));
  // The cycles start when the boot-up's transfers are over, on the bus's clock.
  start_ns_ = now_ns();
  cycle_due_ns_ = start_ns_;
  for (const auto& bus : buses_) wire_before_cycles_.push_back(bus->wire_counters());
  loop_->start(loop_time(start_ns_));
}

VirtualBusRun::~VirtualBusRun() = default;

std::int64_t VirtualBusRun::now_ns() const noexcept { return buses_.front()->now_ns(); }

std::chrono::microseconds VirtualBusRun::loop_time(std::int64_t bus_ns) const noexcept {
  return std::chrono::microseconds{bus_ns / 1000};
}

const can::VirtualChannel& VirtualBusRun::controller_channel(std::size_t b) const noexcept {
  return controller_channels_[b]->inner();
}

std::optional<std::int64_t> VirtualBusRun::next_delivery_ns() const noexcept {
  std::optional<std::int64_t> next;
  for (const auto& bus : buses_) {
    const std::optional<std::int64_t> n = bus->next_delivery_ns();
    if (n && (!next || *n < *next)) next = n;
  }
  return next;
}

bool VirtualBusRun::pump_one() noexcept {
  const std::optional<std::int64_t> next = next_delivery_ns();
  if (!next) return false;
  // Every bus to that time (on the others nothing is due before it), so that whatever the
  // emulator sends now is sent at the same time on every bus.
  for (const auto& bus : buses_) {
    if (!bus->has_wire()) bus->deliver();
    bus->advance_to(*next);
  }
  emulator_->step(loop_time(cycle_due_ns_));
  resolve_delivered();
  return true;
}

void VirtualBusRun::run_until(std::int64_t time_ns) noexcept {
  for (std::optional<std::int64_t> next = next_delivery_ns(); next && *next <= time_ns; next = next_delivery_ns()) {
    pump_one();
  }
  for (const auto& bus : buses_) bus->advance_to(time_ns);  // no-op where the bus is past it
}

void VirtualBusRun::note_read_done() noexcept {
  if (timings_.size() == cycle_ + 1) timings_.back().feedback_in_ns = now_ns();
}

void VirtualBusRun::note_write_done() noexcept {
  if (command_targets_.size() != cycle_ || timings_.size() != cycle_ + 1) return;
  std::array<std::uint64_t, 3> targets{};
  for (std::size_t c = 0; c < controller_channels_.size(); ++c) {
    targets[c] = controller_channels_[c]->inner().counters().frames_sent;
  }
  command_targets_.push_back(targets);
}

void VirtualBusRun::resolve_delivered() noexcept {
  detail::resolve_command_deliveries<can::VirtualChannel>(timings_, command_targets_, first_undelivered_,
                                                          controller_inner_);
}

bool VirtualBusRun::cycle() noexcept {
  if (ended_) return false;
  const std::int64_t due = start_ns_ + static_cast<std::int64_t>(cycle_) * period_.count() * 1000;
  run_until(due);
  // Cycle k's time for both sides is k periods (lockstep: the plant steps one period per SYNC,
  // however long the bus took), the bus's own clock only orders and times the frames.
  cycle_due_ns_ = due;
  emulator_->step(loop_time(due));  // heartbeats and the other time-driven work
  if (timings_.size() < timings_.capacity()) {
    timings_.push_back(CycleTiming{.cycle = cycle_, .sync_due_ns = due, .sync_sent_ns = now_ns()});
  } else {
    ++timings_beyond_;
  }
  const bool more = loop_->cycle(loop_time(due));
  if (timings_.size() == cycle_ + 1) {
    timings_.back().complete = readings_fresh(*hand_);
    timings_.back().stepped = loop_->stepped();
    timings_.back().compute_us = loop_->last_compute_us();
  }
  resolve_delivered();
  ++cycle_;
  ended_ = !more;
  return more;
}

void VirtualBusRun::finish() noexcept {
  hand_timed_->stop();
  while (pump_one()) {
  }
  resolve_delivered();
}

const rig_record::PlantTruthSample* VirtualBusRun::truth(std::uint64_t sync) noexcept {
  if (emulator_->cycles() != sync) return nullptr;
  rig_loop::fill_plant_truth(emulator_->state(), charts_, sync, truth_);
  return &truth_;
}

}  // namespace handrig::rig_virtual_bus
