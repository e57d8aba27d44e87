#pragma once
// The hand on the bus, as the grasp controller meets it (grasp_controller::HandInterface): a BusMaster
// per channel (NMT master, SYNC and heartbeat producer, node 0x01) and the nine proxies of
// drivers/nodes (joint controller 0x10+f, F/T sensor 0x20+f, tactile array 0x30+f for finger f).
// docs/controller.md "On the bus". One cycle:
//
//   read(now, inputs)    what arrived since the last wait (late TPDOs: their devices are
//                        waited for again), NMT starts that are due, SYNC k on every channel, master heartbeat;
//                        then every channel is received until each master says its cycle is
//                        complete (every TPDO its proxies owe SYNC k is in, BusMaster::
//                        cycle_complete) or `receive_wait` has passed (a guard against hangs,
//                        not a clock: lockstep waits on the channel, never sleeps; the
//                        in-process channel never blocks, so there it takes what has been
//                        delivered); the readings become ControllerInputs (freshness from the
//                        proxies' stamps, health from their DeviceState; a reading that did not
//                        come is its last value marked held, and counted per kind)
//   write(now, record)   the controller's set-points to the proxies, RPDOs for SYNC k+1
//
// `now` is the loop's time (lockstep: cycles x period, as the emulator's); the controller's
// clock is now - the time of start().
//
// Set-up (the constructor) allocates and throws std::invalid_argument naming what is wrong;
// nothing in the cycle allocates or throws: errors are counters (BusHandCounters).

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "handrig/can/channel.hpp"
#include "handrig/canopen/device_dictionary.hpp"
#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/grasp_controller/hand_interface.hpp"
#include "handrig/nodes/bus_master.hpp"
#include "handrig/nodes/force_torque_proxy.hpp"
#include "handrig/nodes/joint_controller_proxy.hpp"
#include "handrig/nodes/tactile_proxy.hpp"

namespace handrig::bus_hand {

inline constexpr std::size_t kFingers = grasp_controller::kFingers;

enum class BusLayout : std::uint8_t {
  one_bus,         ///< all nine devices on one channel
  bus_per_finger,  ///< finger f's three devices on channel f (the protocol's default layout)
};

struct BusHandConfig {
  BusLayout layout{BusLayout::one_bus};
  /// The SYNC period (the controller's cycle) [us].
  std::chrono::microseconds period{1000};
  /// How long read() waits for a SYNC's TPDOs at most [ns] (lockstep: long, the devices answer
  /// when they have computed; real time: less than the period).
  std::chrono::nanoseconds receive_wait{std::chrono::milliseconds{500}};
  /// Heartbeat consumer time of every proxy: three of the devices' producer periods
  /// (canopen::kHeartbeatPeriod, 100 ms) and 50 ms for the producer's and the consumer's jitter,
  /// so that two heartbeats lost in a row are ridden through and the third makes the device
  /// lost (CiA 301: the consumer time must exceed the producer time; docs/controller.md "Riding
  /// through frame loss"). A device that truly stops is found sooner by the staleness budget.
  std::chrono::microseconds heartbeat_timeout{3 * canopen::kHeartbeatPeriod + std::chrono::milliseconds{50}};
  /// Every proxy's staleness budget (nodes::ProxyConfig): a device expected to send process
  /// data that sends none in more consecutive cycles than this is lost [cycles]. Within it, the
  /// missing readings are held (FingerReadings) and counted (BusHandCounters).
  std::uint32_t staleness_budget_cycles{20};
  /// The tactile arrays' scan period in SYNCs: configure_devices writes it (object 0x2200).
  std::uint16_t tactile_period_sync_cycles{10};
  /// The heartbeat producer time configure_devices gives every device (0x1017), whole ms; the
  /// consumer time above must exceed it (CiA 301).
  std::chrono::milliseconds device_heartbeat_period{std::chrono::duration_cast<std::chrono::milliseconds>(canopen::kHeartbeatPeriod)};
  /// The time after which a device calls the master's heartbeat lost (0x1016), whole ms; it
  /// must exceed master.heartbeat_period.
  std::chrono::milliseconds master_heartbeat_consumer_time{150};
  /// The device each node must be (0x1000 and 0x1018, read by configure_devices), indexed as
  /// device(): d = 3 f + 0 joint controller, 1 F/T sensor, 2 tactile array. Empty: the
  /// protocol's own device of that profile (canopen::default_identity), any serial number. A
  /// serial number of 0 is not checked.
  std::array<std::optional<canopen::DeviceIdentity>, 3 * kFingers> identities{};
  /// configure_devices waits this long for each SDO answer.
  std::chrono::milliseconds sdo_response_timeout{500};
  nodes::BusMasterConfig master{};
};

/// The grasp controller as it must be configured to read this bus: the bus's tactile scale
/// (8-bit codes of canopen::kTactilePressureKpaPerCount) and the SYNC period as its cycle.
/// Throws std::invalid_argument for a period that is not > 0.
grasp_controller::GraspControllerConfig controller_config_on_bus(const grasp_controller::GraspControllerConfig& controller,
                                                        std::chrono::microseconds period);

struct BusHandCounters {
  std::uint64_t cycles{0};
  /// Cycles in which some expected TPDO had not arrived when the wait ended.
  std::uint64_t incomplete_cycles{0};
  /// Receive calls that failed with something other than a time-out.
  std::uint64_t receive_errors{0};
  std::uint64_t frames_received{0};
  /// Finger-cycles whose joint feedback was not fresh while the finger was commanded: its last
  /// set-point was sent again (a CSP drive holds it; the drive's RPDO watchdog stays fed).
  std::uint64_t held_setpoints{0};
  /// Readings held, per kind: cycles in which an operational joint controller's feedback or an
  /// F/T sensor's sample was not fresh (its last value passed on, marked), and scans an
  /// operational tactile array owed that did not come (one per scan period the last scan was
  /// held past).
  std::uint64_t held_joint_readings{0};
  std::uint64_t held_force_readings{0};
  std::uint64_t held_tactile_scans{0};
  /// Set-points the proxies refused to encode (out of the protocol's range).
  std::uint64_t refused_commands{0};
};

/// One finger's devices on the controller's side.
struct FingerProxies {
  std::unique_ptr<nodes::JointControllerProxy> joint{};
  std::unique_ptr<nodes::ForceTorqueProxy> force_torque{};
  std::unique_ptr<nodes::TactileProxy> tactile{};
};

class BusHand final : public grasp_controller::HandInterface {
 public:
  /// `channels` (not owned, must outlive this): 1 for one_bus, 3 for bus_per_finger. `diagnostics`
  /// (not owned, may be null) receives every frame a proxy drops. Throws std::invalid_argument.
  BusHand(const BusHandConfig& config, std::span<can::Channel* const> channels,
          nodes::DiagnosticSink* diagnostics = nullptr);
  ~BusHand() override;

  /// Bring-up wanted: every device to NMT operational (BusMaster::bring_up_all), the drives
  /// through CiA 402 to operation enabled (JointControllerProxy::enable). `now` starts the
  /// controller's clock. The supervisor's bring_up phase waits for the devices.
  void start(std::chrono::microseconds now) noexcept override;
  grasp_controller::HandRead read(std::chrono::microseconds now, grasp_controller::ControllerInputs& inputs) noexcept override;
  /// Sends the set-points: the commanded fingers' own; a finger whose feedback was not fresh
  /// gets its last position set-point again (a CSP drive holds it, and its RPDO watchdog stays
  /// fed); in bring_up a drive already enabled is held where it is. Then the RPDOs go out.
  void write(std::chrono::microseconds now, const grasp_controller::CycleRecord* record) noexcept override;
  /// NMT stop, then reset node, to every device: the end of a run.
  void stop() noexcept override;

  /// Receives what is pending on every channel without waiting (boot-up messages before start).
  void poll(std::chrono::microseconds now) noexcept;
  /// NMT reset node to every device (0 = all): each answers with its boot-up message, so a
  /// controller started after the devices learns them (rig control does this first).
  void reset_devices() noexcept;
  /// The boot-up of every device by SDO, before NMT start (CiA 302's "boot slave"), one device
  /// after the other: reads 0x1000 and 0x1018 and refuses a device that is not the one
  /// config().identities names, then writes the heartbeat producer time, the consumer time of
  /// the master's heartbeat and (tactile arrays) the scan period. Set-up, not the cycle: it
  /// waits on the channels (frames that are not its answers go to the masters), allocates,
  /// and throws std::runtime_error naming the node, what was expected and what was found, or
  /// the transfer that failed. Returns the number of SDO transfers made.
  std::size_t configure_devices(std::chrono::microseconds now);

  [[nodiscard]] const FingerProxies& finger(std::size_t f) const noexcept { return fingers_[f]; }
  [[nodiscard]] const nodes::BusMaster& master(std::size_t channel) const noexcept { return *masters_[channel]; }
  [[nodiscard]] std::size_t channel_count() const noexcept { return channels_.size(); }
  [[nodiscard]] const can::Channel& channel(std::size_t c) const noexcept { return *channels_[c]; }
  [[nodiscard]] const BusHandCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const BusHandConfig& config() const noexcept { return config_; }
  /// The controller's clock [s]: now - the time of start().
  [[nodiscard]] double time_s(std::chrono::microseconds now) const noexcept;
  /// Health of finger f's three devices, as the supervisor sees it.
  [[nodiscard]] grasp_controller::FingerHealth health(std::size_t f) const noexcept;
  /// Device d of finger d / 3: d % 3 = 0 joint controller, 1 F/T sensor, 2 tactile array.
  [[nodiscard]] const nodes::DeviceProxy& device(std::size_t d) const noexcept;
  static constexpr std::size_t kDevices = 3 * kFingers;

 private:
  [[nodiscard]] std::size_t channel_of(std::size_t finger) const noexcept;
  bool receive(std::chrono::microseconds now) noexcept;
  /// Dispatches what channel c holds now, without waiting.
  void drain(std::size_t c, std::chrono::microseconds now) noexcept;
  void fill_inputs(std::chrono::microseconds now, grasp_controller::ControllerInputs& inputs) const noexcept;
  void count_held(const grasp_controller::ControllerInputs& inputs) noexcept;

  BusHandConfig config_{};
  std::vector<can::Channel*> channels_{};
  std::array<FingerProxies, kFingers> fingers_{};
  std::vector<std::vector<nodes::DeviceProxy*>> channel_proxies_{};
  std::vector<std::unique_ptr<nodes::BusMaster>> masters_{};
  std::chrono::microseconds started_at_{0};
  std::array<nodes::JointArray, kFingers> last_setpoint_{};
  std::array<bool, kFingers> have_setpoint_{};
  BusHandCounters counters_{};
};

}  // namespace handrig::bus_hand
