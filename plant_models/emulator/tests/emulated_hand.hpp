#pragma once
// The emulated hand on the in-process bus with the controller's side of drivers/nodes (BusMaster
// + 9 proxies) as the controller, in lockstep: one cycle() is one SYNC period of virtual time.
// Optionally a listener channel records the bus in candump format (BusRecorder).

#include <array>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "handrig/can/bus_recorder.hpp"
#include "handrig/can/virtual_bus.hpp"
#include "handrig/emulator/hand_emulator.hpp"
#include "handrig/nodes/bus_master.hpp"
#include "handrig/nodes/force_torque_proxy.hpp"
#include "handrig/nodes/joint_controller_proxy.hpp"
#include "handrig/nodes/tactile_proxy.hpp"

namespace handrig::emulator::testing {

using namespace std::chrono_literals;
inline constexpr std::size_t kFingers = hand_description::kFingers;

class CountingSink final : public nodes::DiagnosticSink {
 public:
  void on_dropped_frame(const nodes::DroppedFrame& dropped) noexcept override {
    ++reports;
    last = dropped;
  }
  int reports{0};
  nodes::DroppedFrame last{};
};

/// Keeps every event in memory (tests only: it allocates).
class RecordingEvents final : public EventSink {
 public:
  void on_event(const Event& event) noexcept override { events.push_back(event); }
  std::vector<Event> events{};
};

class EmulatedHand {
 public:
  explicit EmulatedHand(const EmulatorConfig& config = {}, std::optional<std::filesystem::path> record_to = {},
                        can::VirtualBusConfig bus_config = {})
      : bus{bus_config}, master_channel{bus, "master"} {
    const std::size_t channels = config.layout == ChannelLayout::one_bus ? 1 : kFingers;
    for (std::size_t c = 0; c < channels; ++c) {
      emulator_channels.push_back(std::make_unique<can::VirtualChannel>(bus, "emu" + std::to_string(c)));
      emulator_channel_ptrs.push_back(emulator_channels.back().get());
    }
    if (record_to) {
      listener = std::make_unique<can::VirtualChannel>(bus, "listen", can::VirtualChannelOptions{.receive_queue_capacity = 4096});
      recorder = std::make_unique<can::BusRecorder>(*record_to);
    }
    emulator = std::make_unique<HandEmulator>(config, emulator_channel_ptrs, &events);
    std::vector<nodes::DeviceProxy*> all;
    for (std::size_t f = 0; f < kFingers; ++f) {
      joints[f] = std::make_unique<nodes::JointControllerProxy>(
          nodes::ProxyConfig{.node = canopen::joint_controller_node(f), .diagnostics = &sink});
      ft[f] = std::make_unique<nodes::ForceTorqueProxy>(
          nodes::ProxyConfig{.node = canopen::force_torque_node(f), .diagnostics = &sink});
      tactile[f] = std::make_unique<nodes::TactileProxy>(
          nodes::ProxyConfig{.node = canopen::tactile_node(f), .diagnostics = &sink},
          canopen::TactileScanSchedule{.period_sync_cycles = config.nodes.tactile_period_sync_cycles});
    }
    for (auto& p : joints) all.push_back(p.get());
    for (auto& p : ft) all.push_back(p.get());
    for (auto& p : tactile) all.push_back(p.get());
    master = std::make_unique<nodes::BusMaster>(nodes::BusMasterConfig{}, all);
  }

  void record() {
    if (!listener) return;
    can::Received r{};
    while (!listener->receive(r, 0ns)) {
      if (r.kind == can::Received::Kind::frame) (void)recorder->record(r.timestamp_ns, "vcan0", r.frame);
    }
  }

  /// One lockstep cycle: SYNC -> emulator (plant step, TPDOs) -> master reads -> control law ->
  /// RPDOs -> emulator stores them. `after_sync` runs once the emulator answered SYNC k, when
  /// emulator->state() is the state its TPDOs carry.
  template <typename ControlLaw, typename AfterSync>
  void cycle(ControlLaw&& control_law, AfterSync&& after_sync) {
    master->begin_cycle(now, master_channel);
    bus.deliver();
    emulator->step(now);
    after_sync();
    bus.deliver();
    master->receive(now, master_channel);
    control_law();
    master->end_cycle(now, master_channel);
    bus.deliver();
    emulator->step(now);
    bus.deliver();
    record();
    now += 1ms;
    bus.advance_time(1ms);
  }
  template <typename ControlLaw>
  void cycle(ControlLaw&& control_law) {
    cycle(control_law, [] {});
  }
  void cycle() { cycle([] {}, [] {}); }

  /// The control law of most tests: every finger holds the initial grasp.
  void hold_grasp() {
    for (std::size_t f = 0; f < kFingers; ++f) joints[f]->command_positions(grasp(f));
  }
  void cycle_holding() {
    cycle([this] { hold_grasp(); });
  }
  [[nodiscard]] nodes::JointArray grasp(std::size_t finger) const {
    nodes::JointArray q{};
    for (std::size_t j = 0; j < q.size(); ++j) q[j] = emulator->initial_joints()[finger](static_cast<int>(j));
    return q;
  }

  void power_on() {
    emulator->step(now);
    bus.deliver();
    master->receive(now, master_channel);
    record();
  }

  /// Enables every proxy and runs cycles (holding the grasp once a drive is operational) until all
  /// report operational; returns the number of cycles, -1 after `max_cycles`.
  int bring_up(int max_cycles = 50) {
    master->bring_up_all();
    for (auto& p : joints) p->enable();
    for (int c = 1; c <= max_cycles; ++c) {
      cycle([this] {
        for (std::size_t f = 0; f < kFingers; ++f) {
          if (joints[f]->state() == nodes::DeviceState::operational) joints[f]->command_positions(grasp(f));
        }
      });
      if (master->all_in(nodes::DeviceState::operational)) return c;
    }
    return -1;
  }

  can::VirtualBus bus;
  can::VirtualChannel master_channel;
  std::vector<std::unique_ptr<can::VirtualChannel>> emulator_channels{};
  std::vector<can::Channel*> emulator_channel_ptrs{};
  std::unique_ptr<can::VirtualChannel> listener{};
  std::unique_ptr<can::BusRecorder> recorder{};
  std::chrono::microseconds now{1s};
  RecordingEvents events{};
  CountingSink sink{};
  std::unique_ptr<HandEmulator> emulator{};
  std::array<std::unique_ptr<nodes::JointControllerProxy>, kFingers> joints{};
  std::array<std::unique_ptr<nodes::ForceTorqueProxy>, kFingers> ft{};
  std::array<std::unique_ptr<nodes::TactileProxy>, kFingers> tactile{};
  std::unique_ptr<nodes::BusMaster> master{};
};

}  // namespace handrig::emulator::testing
