#pragma once
// The controller node against the emulated hand on the in-process bus (drivers/can's VirtualBus),
// in lockstep: one cycle() is one SYNC period of the controller's time. The emulator is
// configured as the experiment places the grasp (object centre, the contacts given to the
// fingers, 0.5 mm of squeeze); its plant is the truth the controller does not see.

#include <array>
#include <chrono>
#include <memory>
#include <vector>

#include "handrig/can/virtual_bus.hpp"
#include "handrig/controller_node/controller_node.hpp"
#include "handrig/emulator/hand_emulator.hpp"
#include "handrig/rig/control_config.hpp"

namespace handrig::rig::testing {

using namespace std::chrono_literals;

/// The emulator for an experiment: its object, grasp and SYNC period, faults as given.
inline emulator::EmulatorConfig emulator_for(const ControlConfig& config) {
  emulator::EmulatorConfig e{};
  e.plant.sync_period_s = static_cast<double>(config.node.period.count()) * 1e-6;
  e.plant.world.object_radius_m = config.node.controller.manipulation.object_radius_m;
  e.plant.world.object_mass_kg = config.node.controller.object_mass_kg;
  e.initial.object_position_m = config.object_position_m;
  for (std::size_t f = 0; f < control::kFingers; ++f)
    e.initial.sites[f] = hand::object_chart_site(config.initial_contacts_rad[f](0), config.initial_contacts_rad[f](1));
  e.initial.depth_m = 0.5e-3;
  e.layout = config.node.layout == controller_node::BusLayout::one_bus ? emulator::ChannelLayout::one_bus
                                                                       : emulator::ChannelLayout::bus_per_finger;
  e.nodes.tactile_period_sync_cycles = config.node.tactile_period_sync_cycles;
  return e;
}

class BusHand {
 public:
  explicit BusHand(const ControlConfig& config, const emulator::EmulatorConfig& emulator_config)
  {
    const std::size_t channels = config.node.layout == controller_node::BusLayout::one_bus ? 1 : 3;
    for (std::size_t c = 0; c < channels; ++c) {
      buses.push_back(std::make_unique<can::VirtualBus>(can::VirtualBusConfig{.transmit_queue_capacity = 1024,
                                                                              .seed = 1 + c}));
      controller_channels.push_back(std::make_unique<can::VirtualChannel>(*buses[c], "ctl" + std::to_string(c)));
      emulator_channels.push_back(std::make_unique<can::VirtualChannel>(*buses[c], "emu" + std::to_string(c)));
    }
    std::vector<can::Channel*> ctl;
    std::vector<can::Channel*> emu;
    for (auto& c : controller_channels) ctl.push_back(c.get());
    for (auto& c : emulator_channels) emu.push_back(c.get());
    emulator = std::make_unique<emulator::HandEmulator>(emulator_config, emu);
    node = std::make_unique<controller_node::ControllerNode>(config.node, ctl);
    period = config.node.period;
    // Power on: the devices' boot-up messages, then the bring-up starts.
    emulator->step(now);
    deliver();
    node->poll(now);
    node->start(now);
  }

  /// One lockstep cycle: SYNC -> emulator (plant step, TPDOs) -> controller -> RPDOs -> emulator.
  const control::CycleRecord& cycle() {
    node->begin_cycle(now);
    deliver();
    emulator->step(now);
    deliver();
    node->receive(now, 0ns);
    const control::CycleRecord& rec = node->compute(now);
    node->end_cycle(now);
    deliver();
    emulator->step(now);
    deliver();
    now += period;
    for (auto& b : buses) b->advance_time(period);
    return rec;
  }

  void deliver() {
    for (auto& b : buses) b->deliver();
  }

  std::vector<std::unique_ptr<can::VirtualBus>> buses{};  // one per channel
  std::vector<std::unique_ptr<can::VirtualChannel>> controller_channels{};
  std::vector<std::unique_ptr<can::VirtualChannel>> emulator_channels{};
  std::unique_ptr<emulator::HandEmulator> emulator{};
  std::unique_ptr<controller_node::ControllerNode> node{};
  std::chrono::microseconds now{1s};
  std::chrono::microseconds period{1000};
};

}  // namespace handrig::rig::testing
