#pragma once
// The controller's side of one device: what the rig's controller knows about a node and how it
// talks to it, over the same codecs the node uses and nothing else. A proxy is fed the frames
// of its node (handle), told when a cycle starts (begin_cycle: the master sent SYNC) and asked
// for its receive PDOs (write_commands); BusMaster does all three for a set of proxies.
//
// Each proxy also keeps the per-SYNC arrival book of its device (what a lockstep or real-time
// master waits for): owes_data() says, from begin_cycle on, whether the device owes process
// data to this SYNC (reachable, not NMT-stopped, and it answered the last SYNC it owed; a
// tactile array only in the cycles its scan schedule puts a frame in), delivered() whether it
// came, and settle_cycle() ends the cycle's book: a device that owed and sent nothing is not
// waited for again until it sends, so a silent device costs one wait, not one per cycle, before
// its heartbeat timeout or its staleness budget calls it lost.
//
// Two things call a device lost: its heartbeat consumer (ProxyConfig::heartbeat_timeout), and,
// if the proxy is given one, its staleness budget (ProxyConfig::staleness_budget_cycles): more
// consecutive cycles than the budget in which the device was expected to send process data and
// sent none at all. "Expected" is the profile's schedule (data_expected: every SYNC for a drive
// and an F/T sensor, the five frame cycles of each scan for a tactile array) and, unlike the
// arrival book, does not stop after a miss. A late or malformed frame shows the device is there:
// it ends the run of silent cycles (late and bad data are the readings' business, not a loss).
//
// Every reading carries the counter of the SYNC it was sampled at (the device echoes it in its
// TPDO), its receive time and a `fresh` flag that is true only for the answer to the current
// cycle's SYNC: a frame echoing an older SYNC is late (counted, never fresh), and a frame that
// does not decode is counted, reported to the DiagnosticSink and dropped, so an old value is
// never presented as a new one. After construction nothing allocates; nothing throws in the cycle.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>

#include "handrig/can/channel.hpp"
#include "handrig/canopen/codec_status.hpp"
#include "handrig/canopen/emcy.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/nmt.hpp"

namespace handrig::nodes {

/// What the controller may assume about a device (docs/protocol.md "Proxy states").
enum class DeviceState : std::uint8_t {
  unconfigured,     ///< nothing heard from the device yet (no boot-up, no heartbeat)
  pre_operational,  ///< on the bus, no process data: NMT pre-operational/stopped, or bring-up under way
  operational,      ///< process data flows and (joint controller) the drive is in operation enabled
  fault,            ///< the device reports a fault: an EMCY with a non-zero error register, or a drive fault
  lost,             ///< its heartbeat timed out
};

[[nodiscard]] constexpr const char* to_string(DeviceState state) noexcept {
  switch (state) {
    case DeviceState::unconfigured: return "unconfigured";
    case DeviceState::pre_operational: return "pre_operational";
    case DeviceState::operational: return "operational";
    case DeviceState::fault: return "fault";
    case DeviceState::lost: return "lost";
  }
  return "invalid";
}

/// One frame a proxy dropped, for the log.
struct DroppedFrame {
  canopen::NodeId node{};
  std::uint32_t cob_id{0};
  std::uint8_t length{0};
  canopen::CodecStatus reason{canopen::CodecStatus::ok};
};

/// Where proxies report what they dropped. Called in the cycle: implementations must not block
/// or allocate (count, or copy into a preallocated ring for a logging thread).
class DiagnosticSink {
 public:
  DiagnosticSink() = default;
  DiagnosticSink(const DiagnosticSink&) = delete;
  DiagnosticSink& operator=(const DiagnosticSink&) = delete;
  virtual ~DiagnosticSink() = default;
  virtual void on_dropped_frame(const DroppedFrame& dropped) noexcept = 0;
};

/// ProxyConfig::staleness_budget_cycles: no budget, only the heartbeat consumer calls a device lost.
inline constexpr std::uint32_t kNoStalenessBudget{std::numeric_limits<std::uint32_t>::max()};

struct ProxyConfig {
  canopen::NodeId node{};
  /// Heartbeat consumer time: a device silent for longer is `lost` (default 1.5 x 100 ms, a
  /// generic consumer's; the rig's controller sets its own, bus_hand::BusHandConfig).
  std::chrono::microseconds heartbeat_timeout{std::chrono::milliseconds{150}};
  /// A device expected to send process data that sends none in more consecutive cycles than
  /// this is `lost` [cycles] (kNoStalenessBudget: never by this rule). 0 is allowed: the first
  /// silent cycle loses it.
  std::uint32_t staleness_budget_cycles{kNoStalenessBudget};
  /// Receives a report of every dropped frame; not owned, may be null (then only counted).
  DiagnosticSink* diagnostics{nullptr};
};

struct ProxyCounters {
  /// Decoded and used: heartbeats, EMCY, and process data answering the current cycle's SYNC
  /// (late process data is counted in late_frames instead).
  std::uint64_t frames_accepted{0};
  std::uint64_t malformed_frames{0};    ///< wrong length / format / value out of range: dropped
  std::uint64_t unknown_frames{0};      ///< an id of this node its profile does not define: dropped
  std::uint64_t duplicate_frames{0};    ///< the same process data twice in one cycle: second ignored
  /// Process data echoing another SYNC counter than the current cycle's: the answer to an earlier
  /// SYNC, delivered late. Never fresh; its values are kept only if newer than the reading's.
  /// (Tactile: counted per scan whose completing frame came after frame 4's cycle.)
  std::uint64_t late_frames{0};
  /// Two different process data frames in one cycle that both echo its SYNC counter, so that which
  /// one answers this SYNC cannot be told: the cycle's reading is marked not fresh. Without SYNC
  /// counters (every echo 0) this is the case of a late frame beside the new one; with them only
  /// a faulty sender or a corrupted frame gets here.
  std::uint64_t ambiguous_cycles{0};
  /// Echoing the current SYNC but with an F/T sample counter behind the reading's (a sensor that
  /// restarted unseen, or a corrupted counter): dropped.
  std::uint64_t stale_frames{0};
  /// Operational cycles that ended with no process data answering their SYNC (nothing, or only
  /// late frames).
  std::uint64_t cycles_without_data{0};
  std::uint64_t emergencies{0};         ///< EMCY received (faults and events)
  std::uint64_t heartbeat_timeouts{0};
  /// Times the staleness budget called the device lost (ProxyConfig::staleness_budget_cycles).
  std::uint64_t staleness_timeouts{0};
  std::uint64_t boot_ups{0};
  /// SDO requests to the node and its answers seen in the cycle (a tool's, or the boot-up's
  /// when a requester shares the channel): passed over, never process data.
  std::uint64_t sdo_frames{0};
};

/// The time base of a reading.
struct ReadingStamp {
  /// The counter of the SYNC the reading was sampled at, as the device echoed it (a tactile scan:
  /// the SYNC it was read at, 4 cycles before it completed); 0 if that SYNC had none or nothing
  /// was received yet.
  std::uint8_t sync_counter{0};
  std::chrono::microseconds received_at{0};
  /// Received in the current cycle (since the last begin_cycle) as the unambiguous answer to its
  /// SYNC: the echoed counter equals the current SYNC's (a tactile scan: the scan completed in the
  /// cycle its frame 4 is due).
  bool fresh{false};
};

class DeviceProxy {
 public:
  /// Throws std::invalid_argument for an invalid node id or a non-positive timeout.
  DeviceProxy(const ProxyConfig& config, canopen::DeviceProfile profile);
  DeviceProxy(const DeviceProxy&) = delete;
  DeviceProxy& operator=(const DeviceProxy&) = delete;
  virtual ~DeviceProxy() = default;

  /// Offers a received frame. Returns true if it is this device's (used or dropped), false if it
  /// belongs to another node or is NMT/SYNC.
  bool handle(const can::Frame& frame, std::chrono::microseconds received_at) noexcept;
  /// A SYNC with `sync_counter` went out (or was seen, in a replay): a new cycle starts and every
  /// reading stops being fresh.
  void begin_cycle(std::uint8_t sync_counter, std::chrono::microseconds now) noexcept;
  /// Heartbeat supervision: call once a cycle with the current time.
  void poll(std::chrono::microseconds now) noexcept;

  /// The device owes process data to the current SYNC (fixed at begin_cycle).
  [[nodiscard]] bool owes_data() const noexcept { return owes_data_; }
  /// What it owed this SYNC has come: the reading answering it (joint controller, F/T), or any
  /// process data frame (tactile: one frame of a scan a SYNC).
  [[nodiscard]] virtual bool delivered() const noexcept { return data_seen_this_cycle_; }
  /// The cycle's receiving is over: a device that owed and did not deliver is not waited for
  /// until it sends again.
  void settle_cycle() noexcept;
  /// Sends this cycle's receive PDOs (after the control law). The base sends none.
  virtual void write_commands(std::chrono::microseconds now, can::Channel& channel) noexcept;

  /// Bring-up wanted: BusMaster starts the node (NMT start) whenever it reports pre-operational.
  void request_operational(bool wanted) noexcept { operational_wanted_ = wanted; }
  [[nodiscard]] bool needs_nmt_start(std::chrono::microseconds now,
                                     std::chrono::microseconds retry_interval) const noexcept;
  void on_nmt_start_sent(std::chrono::microseconds now) noexcept;

  [[nodiscard]] DeviceState state() const noexcept;
  /// The NMT state last reported by heartbeat, boot-up, or implied by process data.
  [[nodiscard]] canopen::NmtState nmt_state() const noexcept { return nmt_state_; }
  [[nodiscard]] canopen::NodeId node() const noexcept { return config_.node; }
  [[nodiscard]] canopen::DeviceProfile profile() const noexcept { return profile_; }
  /// The device's error register from its last EMCY (0: no fault active).
  [[nodiscard]] std::uint8_t device_error_register() const noexcept { return device_error_register_; }
  /// The last EMCY received (error_code 0 and producer 0 if none yet).
  [[nodiscard]] const canopen::EmergencyMessage& last_emergency() const noexcept { return last_emergency_; }
  [[nodiscard]] const ProxyCounters& counters() const noexcept { return counters_; }
  /// The cycles in a row, up to the last one begin_cycle closed, in which the device was
  /// expected to send process data and sent none (0 once any of its process data arrives).
  [[nodiscard]] std::uint32_t silent_cycles_in_a_row() const noexcept { return silent_cycles_in_a_row_; }

  /// How many cycles ago the SYNC with `sync_counter` began (0: the current cycle's), found among
  /// the last kSyncHistoryLength SYNCs; empty for counter 0 or a counter none of them had. With
  /// counters repeating every N SYNCs (overflow value) the most recent one is meant, so an age is
  /// unambiguous only below N. E.g. the age of a reading's stamp.sync_counter.
  [[nodiscard]] std::optional<std::uint32_t> sync_age_cycles(std::uint8_t sync_counter) const noexcept;
  static constexpr std::size_t kSyncHistoryLength = 32;

 protected:
  /// A transmit PDO of this device (identified as `kind`): decode it, or call drop().
  virtual void on_process_data(const can::Frame& frame, canopen::MessageKind kind,
                               std::chrono::microseconds received_at) noexcept = 0;
  virtual void on_cycle_begin(std::chrono::microseconds /*now*/) noexcept {}
  /// The device restarted (boot-up message): forget its application state.
  virtual void on_device_reset() noexcept {}
  /// Whether a reachable device owes process data to the SYNC of the cycle just begun (called
  /// by begin_cycle after on_cycle_begin). The base: it is not NMT-stopped and it answered the
  /// last SYNC it owed (every SYNC, as a joint controller or an F/T sensor sends).
  [[nodiscard]] virtual bool data_due() const noexcept;
  /// It owed this SYNC and delivered nothing (settle_cycle). The base stops waiting for it if
  /// it sent no process data at all this cycle.
  virtual void on_data_missed() noexcept;
  /// Whether the device is expected to send process data to the SYNC of the cycle just begun,
  /// for the staleness budget (called by begin_cycle after on_cycle_begin). Unlike data_due it
  /// keeps expecting after a miss: it follows the device's schedule, not the wait. The base: it
  /// has sent process data before, is NMT operational and its heartbeat consumer has not timed
  /// out (every SYNC, as a joint controller or an F/T sensor sends).
  [[nodiscard]] virtual bool data_expected() const noexcept;
  /// Any process data frame of the device arrived in the current cycle (used or not).
  [[nodiscard]] bool data_seen_this_cycle() const noexcept { return data_seen_this_cycle_; }
  /// Beyond NMT operational, what the profile needs to call the device operational.
  [[nodiscard]] virtual bool application_ready() const noexcept { return true; }
  [[nodiscard]] virtual bool application_fault() const noexcept { return false; }

  void drop(const can::Frame& frame, canopen::CodecStatus reason) noexcept;
  /// Process data answering the current SYNC was accepted: the device is operational (PDOs flow
  /// only there).
  void note_process_data() noexcept;
  /// Process data of an earlier SYNC arrived: counted late; it still shows the device operational.
  void note_late_process_data() noexcept;
  [[nodiscard]] std::uint8_t cycle_sync_counter() const noexcept { return cycle_sync_counter_; }
  /// begin_cycle calls so far: the number of the current cycle (0 before the first).
  [[nodiscard]] std::uint64_t cycle_number() const noexcept { return cycles_; }
  /// The number (as cycle_number()) of the most recent of the remembered cycles whose SYNC had
  /// `sync_counter`; false for counter 0 or if none had it.
  [[nodiscard]] bool find_sync_cycle(std::uint8_t sync_counter, std::uint64_t& cycle) const noexcept;
  /// Heard from and its heartbeat consumer has not timed out (the staleness budget aside).
  [[nodiscard]] bool reachable() const noexcept { return seen_ && !lost_; }
  [[nodiscard]] bool operational_wanted() const noexcept { return operational_wanted_; }
  ProxyCounters& mutable_counters() noexcept { return counters_; }
  void send(const can::Frame& frame, can::Channel& channel) noexcept;

 private:
  void on_heartbeat(const canopen::HeartbeatMessage& heartbeat, std::chrono::microseconds received_at) noexcept;
  /// The cycle begin_cycle closes: a cycle the device was expected to send in and stayed silent
  /// lengthens the run of silent cycles; past the budget the device is lost.
  void settle_staleness() noexcept;

  ProxyConfig config_{};
  canopen::DeviceProfile profile_{canopen::DeviceProfile::joint_controller};
  canopen::HeartbeatConsumer heartbeat_;
  canopen::NmtState nmt_state_{canopen::NmtState::boot_up};
  bool seen_{false};
  bool lost_{false};  ///< by the heartbeat consumer
  // The staleness budget.
  bool process_data_seen_{false};
  bool expected_this_cycle_{false};
  std::uint32_t silent_cycles_in_a_row_{0};
  bool stale_{false};  ///< lost by the staleness budget
  bool operational_wanted_{false};
  bool nmt_start_sent_{false};
  std::chrono::microseconds nmt_start_sent_at_{0};
  std::uint8_t device_error_register_{0};
  canopen::EmergencyMessage last_emergency_{};
  std::uint8_t cycle_sync_counter_{0};
  std::uint64_t cycles_{0};
  // The arrival book of the current SYNC.
  bool owes_data_{false};
  bool data_seen_this_cycle_{false};
  bool answering_{true};  ///< sent what it owed the last time it owed something
  /// Counters of the last SYNCs; cycle c's at index c % kSyncHistoryLength.
  std::array<std::uint8_t, kSyncHistoryLength> sync_history_{};
  ProxyCounters counters_{};
};

}  // namespace handrig::nodes
