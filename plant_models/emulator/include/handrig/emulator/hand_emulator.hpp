#pragma once
// The emulated hand on the bus: one HandPlant shared by the 9 device nodes of drivers/nodes
// (joint controller 0x10+f, F/T sensor 0x20+f, tactile array 0x30+f for finger f), each bound to
// the plant through its hardware interface (plant_bindings.hpp), behind frame-level fault
// decorators (fault_channel.hpp), on one channel or one channel per finger.
//
// The cycle (docs/emulator.md "The cycle"). When SYNC k arrives:
//   1. (lockstep) the plant advances one step (config.plant.sync_period_s) with the commands in
//      force, i.e. those the drives applied at SYNC k-1; (real time) the latest state of the
//      plant's own clock is taken instead;
//   2. the fault schedule moves on to cycle k (faults starting or ending now are logged);
//   3. late frames due at k and babble frames go out;
//   4. the nodes handle SYNC k: each drive applies the RPDO received since SYNC k-1 (it becomes
//      the command of the next step), then every node samples the state of step k and sends its
//      TPDOs.
// A RPDO is buffered by its node when it arrives and applied only at the next SYNC, and the plant
// sees commands only at SYNC, so the bus log of a lockstep run is a function of the controller's
// frames alone: two runs with the same inputs give the same bytes.
//
// Time: the caller passes `now` (any monotonic time) into every call, as to the nodes. In
// lockstep a runner derives it from the SYNC count, so nothing depends on the wall clock.
// Set-up throws std::invalid_argument / std::runtime_error naming what is wrong; after it
// handle()/step()/poll() allocate nothing and never throw.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <numbers>
#include <span>
#include <thread>
#include <utility>
#include <vector>

#include "handrig/can/channel.hpp"
#include "handrig/emulator/event_log.hpp"
#include "handrig/emulator/fault_channel.hpp"
#include "handrig/emulator/faults.hpp"
#include "handrig/emulator/plant_bindings.hpp"
#include "handrig/nodes/force_torque_node.hpp"
#include "handrig/nodes/joint_controller_node.hpp"
#include "handrig/nodes/tactile_node.hpp"
#include "handrig/hand_plant/hand_plant.hpp"

namespace handrig::emulator {

enum class TimeMode : std::uint8_t {
  lockstep,   ///< the plant advances exactly one step per SYNC
  real_time,  ///< the plant follows the monotonic clock at the SYNC period on its own thread
};

enum class ChannelLayout : std::uint8_t {
  one_bus,         ///< all 9 devices on one channel
  bus_per_finger,  ///< finger f's three devices on channel f
};

/// The object and the fingers at power-on.
struct InitialState {
  /// Centre of the sphere in W [m], at rest. Radius and mass are plant.world's.
  kinematics::Vec3 object_position_m{0.0, 0.0, 0.56};
  /// Contact site of each finger on the sphere; default the paper's equator grasp (longitudes
  /// equal to the fingers' base angles).
  std::array<hand_description::ContactSite, hand_description::kFingers> sites{
      hand_description::ContactSite{2.0 * std::numbers::pi / 3.0, 0.0}, hand_description::ContactSite{0.0, 0.0},
      hand_description::ContactSite{-2.0 * std::numbers::pi / 3.0, 0.0}};
  /// How far each fingertip is commanded into the sphere [m] (0.5 mm: 15 N of contact spring).
  double depth_m{0.5e-3};
  /// Use these joint positions [rad] instead of solving the grasp from the sites.
  bool use_joint_positions{false};
  std::array<hand_description::FingerJoints, hand_description::kFingers> joint_positions_rad{};
};

/// Bus-side settings of the 9 nodes (docs/protocol.md gives their meaning).
struct EmulatorNodeSettings {
  std::chrono::microseconds heartbeat_period{canopen::kHeartbeatPeriod};
  std::chrono::microseconds master_heartbeat_timeout{std::chrono::milliseconds{150}};
  std::uint8_t sync_counter_overflow{canopen::kMaxSyncCounterOverflow};
  std::uint8_t rpdo_timeout_cycles{3};
  double following_error_window_rad{0.05};
  std::uint16_t tactile_period_sync_cycles{10};
  /// Devices that report another identity (object 0x1018) than the protocol's own: a stand-in
  /// for a different device at that node, for the master's boot-up to refuse. The others report
  /// canopen::default_identity with their node id as serial number.
  std::vector<std::pair<DeviceRef, canopen::DeviceIdentity>> identities{};
};

/// The plant as the emulator runs it unless told otherwise: its tactile arrays' converter is the
/// bus's (8-bit codes of canopen::kTactilePressureKpaPerCount), so a taxel's code goes on the bus
/// as it is, the same code the in-process run's plant gives (rig_resolve::bus_tactile_scale()):
/// one pressure scale, no second rounding.
hand_plant::HandPlantConfig default_emulated_plant();

struct EmulatorConfig {
  /// The plant; its sync_period_s is the SYNC period of both time modes. A tactile converter
  /// other than the bus's is re-encoded to bus counts (plant_bindings.hpp).
  hand_plant::HandPlantConfig plant{default_emulated_plant()};
  InitialState initial{};
  EmulatorNodeSettings nodes{};
  ChannelLayout layout{ChannelLayout::one_bus};
  TimeMode time_mode{TimeMode::lockstep};
  /// Seed of the frame-fault generators (channel c uses seed + c).
  std::uint64_t fault_seed{1};
  /// The fault schedule (at most kMaxFaults).
  std::vector<FaultSpec> faults{};
  /// Frames a late fault can hold per channel.
  std::size_t held_frames_per_channel{256};
};

struct EmulatorCounters {
  std::uint64_t cycles{0};          ///< SYNCs that started a cycle (plant steps in lockstep)
  std::uint64_t plant_errors{0};    ///< HandPlant::step failures
  std::uint64_t faults_started{0};
  std::uint64_t faults_ended{0};
  std::uint64_t faults_rejected{0};
  std::uint64_t frames_handled{0};  ///< frames received from the channels
  std::uint64_t overruns{0};        ///< real time: steps that ended after their next deadline
  std::uint64_t real_time_steps{0};
  std::int64_t worst_late_us{0};    ///< real time: the largest overrun
};

class HandEmulator {
 public:
  /// `channels` (not owned, must outlive this): 1 for one_bus, 3 for bus_per_finger. `events`
  /// (not owned, may be null) receives fault start/end and overruns.
  HandEmulator(const EmulatorConfig& config, std::span<can::Channel* const> channels, EventSink* events = nullptr);
  ~HandEmulator();
  HandEmulator(const HandEmulator&) = delete;
  HandEmulator& operator=(const HandEmulator&) = delete;

  /// Handles every frame the channels hold now (zero-timeout receive), channel by channel, then
  /// the time-driven work (boot-up, heartbeats). For the in-process bus.
  void step(std::chrono::microseconds now) noexcept;
  /// Handles one frame received on channel `channel` (for a runner that waits itself).
  void handle(std::size_t channel, const can::Frame& frame, std::chrono::microseconds now) noexcept;
  /// Time-driven work of every node (boot-up message, heartbeats, master heartbeat supervision).
  void poll(std::chrono::microseconds now) noexcept;
  /// Lockstep time for a runner: the time at which to handle `frame` from `channel`, derived from
  /// the SYNC count alone (cycle k at k SYNC periods; a SYNC that starts cycle k is handled at
  /// k), so that nothing on the bus depends on the wall clock.
  [[nodiscard]] std::chrono::microseconds lockstep_time(std::size_t channel, const can::Frame& frame) const noexcept;
  /// The SYNC period [us].
  [[nodiscard]] std::chrono::microseconds sync_period() const noexcept;

  /// Schedules a fault at run time (spec.start_cycle 0: from the next SYNC). False (and an event
  /// fault_rejected) if it is invalid or the table is full.
  bool inject(const FaultSpec& spec, std::chrono::microseconds now) noexcept;
  /// Ends the device's faults (of `kind` if given). Returns how many ended.
  std::size_t clear(DeviceRef device, const FaultKind* kind, std::chrono::microseconds now) noexcept;
  std::size_t clear_all(std::chrono::microseconds now) noexcept;
  /// Runs a parsed run-time command (parse_fault_command).
  bool apply(const FaultCommand& command, std::chrono::microseconds now) noexcept;

  /// Real time: starts the plant's thread (absolute deadlines on CLOCK_MONOTONIC at the SYNC
  /// period, from the first SYNC the emulator receives: the plant's time starts with the
  /// controller's, as in lockstep). With `fifo_priority` > 0 the thread asks for SCHED_FIFO at that priority; returns
  /// whether it got it (without CAP_SYS_NICE or an RLIMIT_RTPRIO it runs SCHED_OTHER). Throws
  /// std::logic_error in lockstep mode or if started twice.
  bool start_real_time(int fifo_priority = 0);
  /// Stops and joins it; also done by the destructor.
  void stop_real_time() noexcept;

  /// The plant's state the nodes sampled at the last SYNC (lockstep: after that SYNC's step).
  [[nodiscard]] const hand_plant::HandState& state() const noexcept { return snapshot_; }
  [[nodiscard]] const std::array<hand_description::FingerJoints, hand_description::kFingers>& initial_joints() const noexcept {
    return initial_joints_;
  }
  [[nodiscard]] EmulatorCounters counters() const noexcept;
  /// Real time: how late the plant thread woke for its steps (clock_nanosleep to an absolute
  /// deadline): 1 us bins up to kWakeLatenessBins us, beyond counted in the last. Read it after
  /// stop_real_time(). `percentile_us(p)`: the smallest bin with at least p % of the wake-ups at
  /// or below it (nearest rank; NaN before any).
  struct WakeLateness {
    std::uint64_t count{0};
    double max_us{0.0};
    std::vector<std::uint32_t> bins{};
    [[nodiscard]] double percentile_us(double p) const noexcept;
  };
  static constexpr std::size_t kWakeLatenessBins = 20'000;
  [[nodiscard]] const WakeLateness& real_time_wake_lateness() const noexcept { return rt_wake_; }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return counters_.cycles; }
  [[nodiscard]] const EmulatorConfig& config() const noexcept { return config_; }
  /// The plant itself: in real time only while its thread is stopped (it steps the plant).
  [[nodiscard]] const hand_plant::HandPlant& plant() const noexcept { return *plant_; }

  [[nodiscard]] const nodes::JointControllerNode& joint_node(std::size_t finger) const { return *joint_nodes_.at(finger); }
  [[nodiscard]] const nodes::ForceTorqueNode& ft_node(std::size_t finger) const { return *ft_nodes_.at(finger); }
  [[nodiscard]] const nodes::TactileNode& tactile_node(std::size_t finger) const { return *tactile_nodes_.at(finger); }
  [[nodiscard]] const PlantJointBinding& joint_binding(std::size_t finger) const { return *joint_bindings_.at(finger); }
  [[nodiscard]] const FaultChannel& fault_channel(std::size_t channel) const { return *fault_channels_.at(channel); }
  [[nodiscard]] std::size_t channel_count() const noexcept { return fault_channels_.size(); }
  /// Faults scheduled or active now.
  [[nodiscard]] std::size_t faults_pending() const noexcept;
  [[nodiscard]] std::size_t faults_active() const noexcept;

 private:
  enum class SlotState : std::uint8_t { empty, scheduled, active };
  struct FaultSlot {
    SlotState state{SlotState::empty};
    FaultSpec spec{};
    std::array<double, 6> captured{};  ///< stuck F/T without values: the reading at the start
    std::array<std::uint8_t, canopen::kTaxelsPerScan> captured_image{};
    nodes::JointArray captured_joints{};
  };

  void begin_cycle(std::chrono::microseconds now) noexcept;
  void advance_faults(std::chrono::microseconds now) noexcept;
  void activate(FaultSlot& slot) noexcept;
  void apply_faults() noexcept;
  void log(EventKind kind, std::chrono::microseconds now, const FaultSpec* spec, const char* detail = nullptr,
           std::int64_t late_us = 0) noexcept;
  bool schedule(const FaultSpec& spec, std::chrono::microseconds now) noexcept;
  void publish_commands() noexcept;
  void real_time_loop() noexcept;
  [[nodiscard]] std::uint8_t node_of(DeviceRef device) const noexcept;
  [[nodiscard]] std::size_t channel_of(std::size_t finger) const noexcept;

  EmulatorConfig config_{};
  EventSink* events_{nullptr};
  std::unique_ptr<hand_plant::HandPlant> plant_{};
  std::array<hand_description::FingerJoints, hand_description::kFingers> initial_joints_{};
  hand_plant::HandState snapshot_{};
  hand_plant::HandCommand commands_{};

  std::array<std::unique_ptr<PlantJointBinding>, hand_description::kFingers> joint_bindings_{};
  std::array<std::unique_ptr<PlantForceTorqueBinding>, hand_description::kFingers> ft_bindings_{};
  std::array<std::unique_ptr<PlantTactileBinding>, hand_description::kFingers> tactile_bindings_{};
  std::array<std::unique_ptr<nodes::JointControllerNode>, hand_description::kFingers> joint_nodes_{};
  std::array<std::unique_ptr<nodes::ForceTorqueNode>, hand_description::kFingers> ft_nodes_{};
  std::array<std::unique_ptr<nodes::TactileNode>, hand_description::kFingers> tactile_nodes_{};

  std::vector<can::Channel*> channels_{};
  std::vector<std::unique_ptr<FaultChannel>> fault_channels_{};
  /// Per channel, its nodes in the order they handle a frame and so answer a SYNC.
  std::vector<std::vector<nodes::DeviceNode*>> channel_nodes_{};
  std::vector<std::uint64_t> syncs_per_channel_{};

  std::array<FaultSlot, kMaxFaults> faults_{};
  EmulatorCounters counters_{};
  std::uint64_t overruns_logged_{0};

  // Real time: the plant's thread and what it shares with the nodes' thread.
  std::thread plant_thread_{};
  std::atomic<bool> running_{false};
  mutable std::mutex shared_mutex_{};
  hand_plant::HandCommand shared_commands_{};  ///< guarded by shared_mutex_
  hand_plant::HandState published_{};          ///< guarded by shared_mutex_
  std::atomic<std::uint64_t> rt_steps_{0};
  std::atomic<std::uint64_t> rt_overruns_{0};
  std::atomic<std::uint64_t> rt_plant_errors_{0};
  std::atomic<std::int64_t> rt_last_late_us_{0};
  std::atomic<std::int64_t> rt_worst_late_us_{0};
  WakeLateness rt_wake_{};  ///< written by the plant thread only, read once it is stopped
  int rt_fifo_priority_{0};
  std::atomic<int> rt_got_fifo_{-1};  ///< -1 not yet known, 0 no, 1 yes
  std::atomic<bool> rt_first_sync_{false};  ///< the plant thread steps from the first SYNC on
};

}  // namespace handrig::emulator
