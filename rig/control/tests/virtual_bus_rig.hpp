#pragma once
// The controller against the emulated hand on the in-process bus (drivers/can's VirtualBus), in
// lockstep, through the rig's one loop as `rig control` runs it: rig_loop::ControlLoop over a
// bus_hand::BusHand. One cycle() is one SYNC period of the controller's time. Controller
// and emulator are configured as `rig run` configures them from the experiment
// (ResolvedExperiment); the emulator's plant is the truth the controller does not see.
//
// One thread runs both sides, so the emulator is stepped from inside the controller's receive:
// the first receive after a SYNC went out delivers the bus and steps the emulator (plant step,
// TPDOs), as the emulator process does when the SYNC reaches it; after the cycle's RPDOs the
// emulator takes them in the same SYNC period.

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "handrig/can/virtual_bus.hpp"
#include "handrig/bus_hand/bus_hand.hpp"
#include "handrig/emulator/hand_emulator.hpp"
#include "handrig/rig_control/control_config.hpp"
#include "handrig/rig_emulate/emulate_config.hpp"
#include "handrig/rig_experiment/manipulation_experiment.hpp"
#include "handrig/rig_loop/control_loop.hpp"
#include "handrig/rig_resolve/resolve.hpp"

#include <yaml-cpp/yaml.h>

namespace handrig::rig_control::testing {

using namespace std::chrono_literals;

/// An experiment as `rig run` resolves it for the bus: the controller's side (`rig control`'s
/// ControlConfig) and the emulator's, read back from the emulator file rig run writes
/// (rig_resolve::emulator_yaml parsed by rig emulate's own parser), so the tests translate
/// nothing themselves.
struct ResolvedExperiment {
  rig_experiment::ManipulationExperiment experiment;
  ControlConfig control;
  emulator::EmulatorConfig emulator;
};

inline ResolvedExperiment resolve_experiment(const rig_experiment::ManipulationExperiment& e) {
  // Interface names only name the channels here (the in-process bus has no interfaces).
  const std::vector<std::string> interfaces = e.bus_layout == "bus_per_finger"
                                                  ? std::vector<std::string>{"vcan0", "vcan1", "vcan2"}
                                                  : std::vector<std::string>{"vcan0"};
  const rig_emulate::EmulateConfig emulate = rig_emulate::parse_emulate_config(
      rig_resolve::emulator_yaml(rig_resolve::emulator_description(e, interfaces, true)), "emulator.yaml");
  return ResolvedExperiment{e, control_config(e), emulate.emulator};
}

inline ResolvedExperiment load_experiment(const std::string& path) {
  return resolve_experiment(rig_experiment::parse_manipulation(YAML::LoadFile(path), path));
}

/// The controller's end of a virtual channel: a receive finding nothing after the controller
/// sent something runs the other side (`pump`: the emulator answering the SYNC) once, for every
/// channel of the hand together (`due` is shared), then looks again.
class PumpedChannel final : public can::Channel {
 public:
  PumpedChannel(can::VirtualBus& bus, std::string name, bool& due, std::function<void()> pump)
      : channel_{bus, std::move(name)}, due_{due}, pump_{std::move(pump)} {}
  std::error_code send(const can::Frame& frame) noexcept override {
    due_ = true;
    return channel_.send(frame);
  }
  std::error_code receive(can::Received& out, std::chrono::nanoseconds timeout) noexcept override {
    std::error_code e = channel_.receive(out, std::chrono::nanoseconds{0});
    if (e && due_) {
      due_ = false;
      pump_();
      e = channel_.receive(out, timeout);
    }
    return e;
  }
  [[nodiscard]] std::string_view name() const noexcept override { return channel_.name(); }
  [[nodiscard]] const can::ChannelCounters& counters() const noexcept override { return channel_.counters(); }

 private:
  can::VirtualChannel channel_;
  bool& due_;
  std::function<void()> pump_;
};

class VirtualBusRig {
 public:
  VirtualBusRig(const ControlConfig& config, const emulator::EmulatorConfig& emulator_config)
      : controller{config.controller}, period{config.hand.period} {
    const std::size_t channels = config.hand.layout == bus_hand::BusLayout::one_bus ? 1 : 3;
    for (std::size_t c = 0; c < channels; ++c) {
      buses.push_back(std::make_unique<can::VirtualBus>(can::VirtualBusConfig{.transmit_queue_capacity = 1024,
                                                                              .seed = 1 + c}));
      controller_channels.push_back(std::make_unique<PumpedChannel>(*buses[c], "ctl" + std::to_string(c), emulator_due, [this] {
        deliver();
        emulator->step(now);
        deliver();
      }));
      emulator_channels.push_back(std::make_unique<can::VirtualChannel>(*buses[c], "emu" + std::to_string(c)));
    }
    std::vector<can::Channel*> ctl;
    std::vector<can::Channel*> emu;
    for (auto& c : controller_channels) ctl.push_back(c.get());
    for (auto& c : emulator_channels) emu.push_back(c.get());
    emulator = std::make_unique<emulator::HandEmulator>(emulator_config, emu);
    bus_hand::BusHandConfig hand_config = config.hand;
    hand_config.receive_wait = 0ns;  // the in-process channel never blocks: take what was delivered
    bus = std::make_unique<bus_hand::BusHand>(hand_config, ctl);
    const double period_s = static_cast<double>(period.count()) * 1e-6;
    loop = std::make_unique<rig_loop::ControlLoop>(
        rig_loop::ControlLoopConfig{.end = {.period_s = period_s,
                                            .max_duration_s = config.max_duration_s,
                                            .run_on_after_fault_s = config.run_on_after_fault_s},
                                    .planned_cycles = static_cast<std::uint64_t>(config.max_duration_s / period_s) + 1},
        *bus, controller);
    // Power on: the devices' boot-up messages, then the bring-up starts.
    emulator->step(now);
    deliver();
    bus->poll(now);
    loop->start(now);
  }

  /// One lockstep cycle of the loop: SYNC -> emulator (plant step, TPDOs) -> controller -> RPDOs
  /// -> emulator. Returns false once the loop's end rule has ended the run.
  bool cycle() {
    const bool more = loop->cycle(now);
    emulator_due = false;
    deliver();
    emulator->step(now);
    deliver();
    now += period;
    for (auto& b : buses) b->advance_time(period);
    return more;
  }

  void deliver() {
    for (auto& b : buses) b->deliver();
  }

  [[nodiscard]] bool stepped() const { return loop->stepped(); }
  [[nodiscard]] const grasp_controller::CycleRecord& record() const { return loop->record(); }
  [[nodiscard]] const grasp_controller::ControllerInputs& inputs() const { return loop->inputs(); }

  grasp_controller::GraspController controller;
  /// The controller sent frames the emulator has not answered yet.
  bool emulator_due{false};
  std::vector<std::unique_ptr<can::VirtualBus>> buses{};  // one per channel
  std::vector<std::unique_ptr<PumpedChannel>> controller_channels{};
  std::vector<std::unique_ptr<can::VirtualChannel>> emulator_channels{};
  std::unique_ptr<emulator::HandEmulator> emulator{};
  std::unique_ptr<bus_hand::BusHand> bus{};
  std::unique_ptr<rig_loop::ControlLoop> loop{};
  std::chrono::microseconds now{1s};
  std::chrono::microseconds period{1000};
};

}  // namespace handrig::rig_control::testing
