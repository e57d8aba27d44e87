#pragma once
// The controller against the emulated hand in one process over the in-process CAN bus
// (drivers/can's VirtualBus), lockstep, through the rig's one loop: rig_loop::ControlLoop over a
// bus_hand::BusHand, the emulator (plant_models/emulator) on the other end of every bus. The
// configuration is the one `rig run` gives `rig control` and `rig emulate` (virtual_bus_config),
// so the run is the bus run without processes, sockets or User-Mode Linux.
//
// With a wire (the experiment's bus.wire) frames take their time on each bus (arbitration by
// identifier, each node's queue FIFO, delivery at the last bit; docs/protocol.md "Bus load"),
// and the run is event-driven on the bus's clock: every frame is delivered at its own time and
// the emulator answers it then (a SYNC's TPDOs go out the moment the SYNC is in), the controller
// waits for its cycle's feedback as long as the wire takes (lockstep: it never gives up on a
// frame still on its way), computes in no bus time, and its RPDOs contend for the wire with
// whatever is still queued. SYNC k is due k periods after the start; it goes out then, or when
// the controller comes back from an overrunning cycle. Both sides' clocks stay the lockstep's
// (cycle k at k periods: the plant steps one period per SYNC), so the wire changes when frames
// arrive, not what the controller computes from them. What that costs each cycle is recorded
// (CycleTiming): the SYNC's lateness, the feedback's and the commands' latencies, whether the
// commands were in before the next SYNC.
//
// One thread runs both sides; nothing in cycle() allocates or throws.

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "handrig/bus_hand/bus_hand.hpp"
#include "handrig/can/virtual_bus.hpp"
#include "handrig/emulator/hand_emulator.hpp"
#include "handrig/rig_control/control_config.hpp"
#include "handrig/rig_experiment/manipulation_experiment.hpp"
#include "handrig/rig_loop/control_loop.hpp"
#include "handrig/rig_loop/signals.hpp"

namespace handrig::rig_virtual_bus {

struct VirtualBusRunConfig {
  /// The controller's side, as `rig control` is configured (rig_control::control_config).
  rig_control::ControlConfig control{};
  /// The emulator's side, as `rig emulate` reads it from the file `rig run` writes.
  emulator::EmulatorConfig emulator{};
  /// Every bus's wire; nullopt: frames take no time (each is delivered at the moment it is sent).
  std::optional<can::WireBitrates> wire{};
  /// Frames a bus holds waiting for the wire; beyond it a send fails (counted by the channel).
  std::size_t transmit_queue_capacity{4096};
};

/// An experiment as `rig run --virtual-bus` runs it: the controller's and the emulator's sides
/// from the resolver (the emulator's read back from rig_resolve::emulator_yaml by rig emulate's
/// parser, as the bus runner hands it over), and the wire from bus.wire. Throws
/// std::invalid_argument naming what cannot run.
VirtualBusRunConfig virtual_bus_config(const rig_experiment::ManipulationExperiment& experiment);

/// Every finger's joint and F/T reading is the answer to the current SYNC.
[[nodiscard]] bool readings_fresh(const bus_hand::BusHand& hand) noexcept;

/// One cycle on the bus's clock [ns since the run's bus epoch, the loop's time x 1000].
struct CycleTiming {
  std::uint64_t cycle{0};
  /// k periods after the start: when SYNC k is due.
  std::int64_t sync_due_ns{0};
  /// When the controller sent it: sync_due_ns, or later after an overrunning cycle.
  std::int64_t sync_sent_ns{0};
  /// read() returned: every TPDO SYNC k is owed in, or none left on its way.
  std::int64_t feedback_in_ns{0};
  /// The last frame the controller sent in this cycle delivered (0: not yet, or the run ended
  /// before).
  std::int64_t commands_delivered_ns{0};
  /// The cycle's feedback was all in when the controller computed: every finger's joint and F/T
  /// reading fresh (the answer to this SYNC). Not read()'s own `complete`, which is true also
  /// when a device it counts silent was not waited for.
  bool complete{false};
  /// The controller stepped in this cycle (it had been brought up).
  bool stepped{false};
  /// The controller's step and write [us of wall time] (no bus time: lockstep).
  double compute_us{0.0};
};

class VirtualBusRun final : public rig_loop::TruthSource {
 public:
  /// Builds buses, emulator, hand, controller and loop, and powers the devices on (their
  /// boot-up messages). Throws std::invalid_argument naming a bad field.
  explicit VirtualBusRun(const VirtualBusRunConfig& config);
  ~VirtualBusRun() override;
  VirtualBusRun(const VirtualBusRun&) = delete;
  VirtualBusRun& operator=(const VirtualBusRun&) = delete;

  /// One cycle: the bus runs to SYNC k's due time (the emulator answering every frame at its
  /// time), then the loop's cycle (read: SYNC, wait for the TPDOs; step; write: RPDOs). Returns
  /// false once the loop has ended the run.
  bool cycle() noexcept;
  /// The end: every frame still on its way delivered (the last cycle's commands, NMT stop), and
  /// their timings recorded.
  void finish() noexcept;

  /// Cycles run so far, in order; a cycle's commands_delivered_ns is filled in when its last
  /// frame is delivered. Capacity: the loop's planned cycles (beyond it cycles are counted in
  /// timings_beyond_capacity(), not kept).
  [[nodiscard]] std::span<const CycleTiming> timings() const noexcept { return timings_; }
  [[nodiscard]] std::uint64_t timings_beyond_capacity() const noexcept { return timings_beyond_; }
  /// The bus's time now [ns].
  [[nodiscard]] std::int64_t now_ns() const noexcept;
  /// The loop's time of the start (bus time zero of the controller's clock) [ns].
  [[nodiscard]] std::int64_t start_ns() const noexcept { return start_ns_; }
  [[nodiscard]] std::chrono::microseconds period() const noexcept { return period_; }
  /// The loop's time of the next cycle [us]: a fault the emulator is given at it lands on it.
  [[nodiscard]] std::chrono::microseconds now() const noexcept {
    return loop_time(start_ns_ + static_cast<std::int64_t>(cycle_) * period_.count() * 1000);
  }

  [[nodiscard]] rig_loop::ControlLoop& loop() noexcept { return *loop_; }
  [[nodiscard]] const rig_loop::ControlLoop& loop() const noexcept { return *loop_; }
  [[nodiscard]] const grasp_controller::GraspController& controller() const noexcept { return *controller_; }
  [[nodiscard]] const bus_hand::BusHand& hand() const noexcept { return *hand_; }
  [[nodiscard]] emulator::HandEmulator& emulator() noexcept { return *emulator_; }
  [[nodiscard]] const emulator::HandEmulator& emulator() const noexcept { return *emulator_; }
  [[nodiscard]] std::size_t bus_count() const noexcept { return buses_.size(); }
  [[nodiscard]] const can::VirtualBus& bus(std::size_t b) const noexcept { return *buses_[b]; }
  /// Bus b's wire counters when the cycles began: the boot-up's frames (boot-up messages, the
  /// master's SDO boot of the devices), before the first SYNC.
  [[nodiscard]] const can::WireCounters& wire_before_cycles(std::size_t b) const noexcept {
    return wire_before_cycles_[b];
  }
  /// The controller's channel on bus b (its counters: frames sent, unsent, drops).
  [[nodiscard]] const can::VirtualChannel& controller_channel(std::size_t b) const noexcept;

  /// The emulator's plant after SYNC `sync` (null if the emulator is at another step).
  const rig_record::PlantTruthSample* truth(std::uint64_t sync) noexcept override;

 private:
  class PumpedChannel;
  class TimedHand;
  friend class PumpedChannel;
  friend class TimedHand;

  /// The earliest delivery on any bus (nullopt: nothing on its way).
  [[nodiscard]] std::optional<std::int64_t> next_delivery_ns() const noexcept;
  /// Delivers the earliest frame on any bus at its time and lets the emulator answer it. False
  /// if nothing is on its way on any bus.
  bool pump_one() noexcept;
  /// Runs every bus up to `time_ns` (frame by frame, the emulator answering each).
  void run_until(std::int64_t time_ns) noexcept;
  void note_read_done() noexcept;
  void note_write_done() noexcept;
  void resolve_delivered() noexcept;
  [[nodiscard]] std::chrono::microseconds loop_time(std::int64_t bus_ns) const noexcept;

  VirtualBusRunConfig config_{};
  std::chrono::microseconds period_{1000};
  std::int64_t start_ns_{0};
  std::vector<can::WireCounters> wire_before_cycles_{};
  std::vector<std::unique_ptr<can::VirtualBus>> buses_{};
  std::vector<std::unique_ptr<PumpedChannel>> controller_channels_{};
  std::vector<const can::VirtualChannel*> controller_inner_{};  ///< their bus ends, for the delivery book
  std::vector<std::unique_ptr<can::VirtualChannel>> emulator_channels_{};
  std::unique_ptr<emulator::HandEmulator> emulator_{};
  std::unique_ptr<bus_hand::BusHand> bus_hand_{};
  std::unique_ptr<TimedHand> hand_timed_{};
  std::unique_ptr<grasp_controller::GraspController> controller_{};
  std::unique_ptr<rig_loop::ControlLoop> loop_{};
  const bus_hand::BusHand* hand_{nullptr};
  rig_loop::TruthCharts charts_;
  rig_record::PlantTruthSample truth_{};
  std::vector<CycleTiming> timings_{};
  /// Per kept cycle, how many frames each controller channel had sent after its write: the
  /// cycle's commands are delivered when every channel has delivered that many.
  std::vector<std::array<std::uint64_t, 3>> command_targets_{};
  std::size_t first_undelivered_{0};
  std::uint64_t timings_beyond_{0};
  std::uint64_t cycle_{0};
  /// The current cycle's due time: the time both sides are given (lockstep).
  std::int64_t cycle_due_ns_{0};
  bool ended_{false};
};

}  // namespace handrig::rig_virtual_bus
