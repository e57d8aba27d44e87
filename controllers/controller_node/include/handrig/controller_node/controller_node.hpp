#pragma once
// The grasp controller on the bus (docs/controller.md "On the bus"): a BusMaster per channel (NMT
// master, SYNC and heartbeat producer, node 0x01), the nine proxies of drivers/nodes (joint
// controller 0x10+f, F/T sensor 0x20+f, tactile array 0x30+f for finger f) and the
// GraspController of controllers/grasp_controller. One cycle:
//
//   begin_cycle(now)      NMT starts that are due, SYNC k on every channel, master heartbeat
//   receive(now, wait)    every channel until each TPDO expected for SYNC k is in, or `wait`
//                         has passed (a guard against hangs, not a clock: lockstep waits on the
//                         channel, never sleeps; the in-process channel never blocks, so there
//                         it takes what has been delivered)
//   compute(now)          readings -> ControllerInputs (freshness from the proxies' stamps,
//                         health from their DeviceState) -> GraspController::step -> set-points
//   end_cycle(now)        RPDOs for SYNC k+1
//
// cycle(now, wait) does the four in order. `now` is the controller's time (lockstep: cycles x
// period, as the emulator's); the controller's clock is now - the time of start().
//
// Which TPDOs a cycle waits for: each device that is not lost, answered its previous expected
// cycle and (joint, F/T) sends every SYNC; a tactile array only in the cycles its scan schedule
// puts a frame in (learnt from the frame indices it sent). A device that missed its expected
// frame is not waited for again until it sends something, so a silent device costs one `wait`,
// not one per cycle, before its heartbeat timeout calls it lost.
//
// Set-up (the constructor) allocates and throws std::invalid_argument naming what is wrong;
// nothing in the cycle allocates or throws: errors are counters (ControllerNodeCounters).

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "handrig/can/channel.hpp"
#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/nodes/bus_master.hpp"
#include "handrig/nodes/force_torque_proxy.hpp"
#include "handrig/nodes/joint_controller_proxy.hpp"
#include "handrig/nodes/tactile_proxy.hpp"

namespace handrig::controller_node {

inline constexpr std::size_t kFingers = control::kFingers;

enum class BusLayout : std::uint8_t {
  one_bus,         ///< all nine devices on one channel
  bus_per_finger,  ///< finger f's three devices on channel f (the protocol's default layout)
};

struct ControllerNodeConfig {
  /// The controller. Its manipulation.tactile.pascal_per_count is replaced by the bus's scale
  /// (canopen::kTactilePressureKpaPerCount) and manipulation.joints.cycle_s by `period`.
  control::GraspControllerConfig controller{};
  BusLayout layout{BusLayout::one_bus};
  /// The SYNC period (the controller's cycle) [us].
  std::chrono::microseconds period{1000};
  /// Heartbeat consumer time of every proxy (1.5 x the devices' 100 ms period).
  std::chrono::microseconds heartbeat_timeout{std::chrono::milliseconds{150}};
  /// The tactile arrays' scan period in SYNCs (as the devices are configured).
  std::uint16_t tactile_period_sync_cycles{10};
  nodes::BusMasterConfig master{};
};

struct ControllerNodeCounters {
  std::uint64_t cycles{0};
  /// Cycles in which some expected TPDO had not arrived when the wait ended.
  std::uint64_t incomplete_cycles{0};
  /// Receive calls that failed with something other than a time-out.
  std::uint64_t receive_errors{0};
  std::uint64_t frames_received{0};
  /// Finger-cycles whose joint feedback was not fresh while the finger was commanded: its last
  /// set-point was sent again (a CSP drive holds it; the drive's RPDO watchdog stays fed).
  std::uint64_t held_setpoints{0};
  /// Set-points the proxies refused to encode (out of the protocol's range).
  std::uint64_t refused_commands{0};
};

/// One finger's devices on the controller's side.
struct FingerProxies {
  std::unique_ptr<nodes::JointControllerProxy> joint{};
  std::unique_ptr<nodes::ForceTorqueProxy> force_torque{};
  std::unique_ptr<nodes::TactileProxy> tactile{};
};

class ControllerNode {
 public:
  /// `channels` (not owned, must outlive this): 1 for one_bus, 3 for bus_per_finger. `diagnostics`
  /// (not owned, may be null) receives every frame a proxy drops. Throws std::invalid_argument.
  ControllerNode(const ControllerNodeConfig& config, std::span<can::Channel* const> channels,
                 nodes::DiagnosticSink* diagnostics = nullptr);
  ~ControllerNode();
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  /// Bring-up wanted: every device to NMT operational (BusMaster::bring_up_all), the drives
  /// through CiA 402 to operation enabled (JointControllerProxy::enable). `now` starts the
  /// controller's clock. The supervisor's bring_up phase waits for the devices.
  void start(std::chrono::microseconds now) noexcept;
  /// Receives what is pending on every channel without waiting (boot-up messages before start).
  void poll(std::chrono::microseconds now) noexcept;

  void begin_cycle(std::chrono::microseconds now) noexcept;
  /// Returns true if every expected TPDO of this SYNC arrived before `wait` ran out.
  bool receive(std::chrono::microseconds now, std::chrono::nanoseconds wait) noexcept;
  const control::CycleRecord& compute(std::chrono::microseconds now) noexcept;
  void end_cycle(std::chrono::microseconds now) noexcept;
  /// begin_cycle, receive, compute, end_cycle.
  const control::CycleRecord& cycle(std::chrono::microseconds now, std::chrono::nanoseconds wait) noexcept;

  /// NMT reset node to every device (0 = all): each answers with its boot-up message, so a
  /// controller started after the devices learns them (rig control does this first).
  void reset_devices() noexcept;
  /// The end of a run: NMT stop to every node (0 = all), then, if `reset`, reset node.
  void stop(bool reset) noexcept;

  [[nodiscard]] const control::GraspController& controller() const noexcept { return *controller_; }
  [[nodiscard]] const control::ControllerInputs& inputs() const noexcept { return inputs_; }
  /// The last cycle's record (a default one, phase bring_up, until the controller has run).
  [[nodiscard]] const control::CycleRecord& record() const noexcept { return record_ != nullptr ? *record_ : idle_record_; }
  /// The controller ran this cycle (it waits for the first joint feedback of every finger).
  [[nodiscard]] bool stepped() const noexcept { return record_ != nullptr; }
  [[nodiscard]] const FingerProxies& finger(std::size_t f) const noexcept { return fingers_[f]; }
  [[nodiscard]] const nodes::BusMaster& master(std::size_t channel) const noexcept { return *masters_[channel]; }
  [[nodiscard]] std::size_t channel_count() const noexcept { return channels_.size(); }
  [[nodiscard]] const can::Channel& channel(std::size_t c) const noexcept { return *channels_[c]; }
  [[nodiscard]] const ControllerNodeCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const ControllerNodeConfig& config() const noexcept { return config_; }
  /// The controller's clock [s]: now - the time of start().
  [[nodiscard]] double time_s(std::chrono::microseconds now) const noexcept;
  /// Health of finger f's three devices, as the supervisor sees it.
  [[nodiscard]] control::FingerHealth health(std::size_t f) const noexcept;

 private:
  // Devices of finger f, index 3 f + d with d = 0 joint, 1 F/T, 2 tactile.
  static constexpr std::size_t kDevices = 3 * kFingers;
  [[nodiscard]] std::size_t channel_of(std::size_t finger) const noexcept;
  void note_frame(const can::Frame& frame) noexcept;
  [[nodiscard]] bool channel_complete(std::size_t channel) const noexcept;
  [[nodiscard]] bool expected(std::size_t device) const noexcept;
  [[nodiscard]] bool arrived(std::size_t device) const noexcept;
  [[nodiscard]] const nodes::DeviceProxy& proxy(std::size_t device) const noexcept;

  ControllerNodeConfig config_{};
  std::vector<can::Channel*> channels_{};
  std::array<FingerProxies, kFingers> fingers_{};
  std::vector<std::vector<nodes::DeviceProxy*>> channel_proxies_{};
  std::vector<std::unique_ptr<nodes::BusMaster>> masters_{};
  std::unique_ptr<control::GraspController> controller_{};
  control::ControllerInputs inputs_{};
  const control::CycleRecord* record_{nullptr};
  control::CycleRecord idle_record_{};
  std::chrono::microseconds started_at_{0};
  std::uint64_t cycle_{0};  ///< begin_cycle calls so far

  // What each device is expected to send in the current cycle, and what it did.
  std::array<bool, kDevices> answering_{};       ///< sent what it was expected to last time
  std::array<bool, kDevices> expected_now_{};    ///< fixed at begin_cycle
  std::array<bool, kDevices> seen_this_cycle_{}; ///< any process data frame of it this cycle
  /// Cycle number in which the next tactile frame of finger f is due (0: not known).
  std::array<std::uint64_t, kFingers> tactile_due_cycle_{};
  std::array<nodes::JointArray, kFingers> last_setpoint_{};
  std::array<bool, kFingers> have_setpoint_{};
  ControllerNodeCounters counters_{};
};

}  // namespace handrig::controller_node
