#pragma once
// The part every device node shares: its face on the bus as CiA 301 describes it (boot-up
// message, NMT slave state machine, heartbeat producer, consumer of the master's heartbeat, SYNC
// counter supervision, EMCY, and the SDO server over the device's object dictionary,
// canopen::device_dictionary), with the device profile (joint controller, F/T sensor, tactile
// array) plugged in through virtual hooks.
//
// The dictionary's communication objects (0x1000..0x1FFF) are served here; the profile's
// (0x2000.. and the CiA 402 area) by read_profile_object / write_profile_object. A write over
// SDO changes the node as the object says (0x1017 the heartbeat period, 0x1016 the supervision of
// the master, 0x1019 the SYNC overflow value, ...). NMT reset communication restores the
// communication objects to the configuration the node was built with, reset node also the
// profile's (on_reset_application).
//
// A node has no clock and no socket: the caller passes the time and the channel into every call
// (`step(now, channel)` receives what is pending, handles it and sends the answers), so the same
// node runs on SocketCAN, on the in-process bus and under lockstep time. After construction
// nothing allocates. Errors in the cycle are counted (NodeCounters), never thrown.

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>

#include "handrig/can/channel.hpp"
#include "handrig/canopen/device_dictionary.hpp"
#include "handrig/canopen/emcy.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/nmt.hpp"
#include "handrig/canopen/sdo_server.hpp"
#include "handrig/canopen/sync.hpp"
#include "handrig/nodes/hardware.hpp"

namespace handrig::nodes {

struct NodeConfig {
  canopen::NodeId node{};
  /// Heartbeat producer time (CiA 301 object 0x1017).
  std::chrono::microseconds heartbeat_period{canopen::kHeartbeatPeriod};
  /// Consumer time of the master's heartbeat (object 0x1016); 0 switches supervision off.
  std::chrono::microseconds master_heartbeat_timeout{std::chrono::milliseconds{150}};
  canopen::NodeId master{canopen::kMasterNode};
  /// The SYNC counter's overflow value N (object 0x1019), 2..240.
  std::uint8_t sync_counter_overflow{canopen::kMaxSyncCounterOverflow};
  /// Object 0x1018. Empty: the profile's identity (canopen::default_identity) with the node id
  /// as serial number.
  std::optional<canopen::DeviceIdentity> identity{};
  /// An SDO transfer whose client has said nothing for this long is aborted (0x05040000), in
  /// the caller's time (CiA 301 leaves the value to the application).
  std::chrono::microseconds sdo_timeout{std::chrono::seconds{1}};
};

/// Counts of what the node saw and did since construction (never reset by NMT).
struct NodeCounters {
  std::uint64_t frames_handled{0};     ///< frames addressed to this node or to all nodes
  std::uint64_t malformed_frames{0};   ///< wrong length / format / value: dropped
  std::uint64_t unknown_frames{0};     ///< an id of this node that its profile does not define
  std::uint64_t syncs_processed{0};    ///< SYNCs handled in operational
  std::uint64_t sync_cycles_missed{0}; ///< summed over SYNC counter gaps
  std::uint64_t emergencies_sent{0};
  std::uint64_t send_errors{0};        ///< Channel::send() failed: the frame is lost
  std::uint64_t sdo_requests{0};       ///< SDO requests to this node handled (not in stopped)
  std::uint64_t sdo_aborts_sent{0};    ///< transfers the server aborted (timeouts included)
};

/// What the node knows about the SYNC it is handling.
struct SyncContext {
  std::uint8_t counter{0};              ///< 1..N, or 0 for a SYNC without counter
  std::chrono::microseconds now{0};     ///< the time the caller passed with the SYNC
};

class DeviceNode {
 public:
  /// Throws std::invalid_argument for an invalid node id, SYNC overflow value, heartbeat or SDO
  /// time.
  explicit DeviceNode(const NodeConfig& config, canopen::DeviceProfile profile);
  DeviceNode(const DeviceNode&) = delete;
  DeviceNode& operator=(const DeviceNode&) = delete;
  virtual ~DeviceNode() = default;

  /// One turn of the node: sends the boot-up message if due, handles every frame the channel
  /// holds now (zero-timeout receive), then does the time-driven work (heartbeat, master
  /// heartbeat supervision). `now` is any monotonic time; it must not go backwards.
  void step(std::chrono::microseconds now, can::Channel& channel) noexcept;
  /// The same for a caller that receives itself (e.g. one socket shared by several nodes):
  /// handles one frame; frames of other nodes are ignored.
  void handle(const can::Frame& frame, std::chrono::microseconds now, can::Channel& channel) noexcept;
  /// Time-driven work only: boot-up message, heartbeat, master heartbeat supervision.
  void poll(std::chrono::microseconds now, can::Channel& channel) noexcept;

  [[nodiscard]] canopen::NmtState nmt_state() const noexcept { return nmt_state_; }
  [[nodiscard]] canopen::NodeId node_id() const noexcept { return config_.node; }
  [[nodiscard]] const NodeCounters& counters() const noexcept { return counters_; }
  /// The error register (object 0x1001) as the node sends it: 0 when no fault is active.
  [[nodiscard]] std::uint8_t error_register() const noexcept;
  [[nodiscard]] bool fault_active(std::uint16_t emcy_code) const noexcept;
  [[nodiscard]] const canopen::DeviceIdentity& identity() const noexcept { return identity_; }
  /// The heartbeat producer time in force (0x1017, changed by SDO).
  [[nodiscard]] std::chrono::microseconds heartbeat_period() const noexcept { return config_.heartbeat_period; }
  /// The master heartbeat consumer time in force (0x1016; 0: not supervised).
  [[nodiscard]] std::chrono::microseconds master_heartbeat_timeout() const noexcept {
    return config_.master_heartbeat_timeout;
  }
  [[nodiscard]] std::uint8_t sync_counter_overflow() const noexcept { return config_.sync_counter_overflow; }
  [[nodiscard]] const canopen::DeviceDictionary& dictionary() const noexcept { return *dictionary_; }

 protected:
  /// A SYNC in NMT operational: sample, apply, send the TPDOs.
  virtual void on_sync(const SyncContext& sync, can::Channel& channel) noexcept = 0;
  /// A receive PDO of this profile (only called in operational; already identified as `kind`).
  virtual void on_receive_pdo(const can::Frame& frame, canopen::MessageKind kind,
                              std::chrono::microseconds now, can::Channel& channel) noexcept = 0;
  /// NMT state changed (after the transition). Boot-up after a reset node also calls
  /// on_reset_application() first.
  virtual void on_nmt_state_changed(canopen::NmtState from, canopen::NmtState to,
                                    can::Channel& channel) noexcept;
  virtual void on_reset_application() noexcept {}
  /// The master's heartbeat timed out (after the EMCY 0x8130 was sent) / came back. The base
  /// clears the heartbeat fault on resume; a profile that latches faults overrides it.
  virtual void on_master_heartbeat_lost(can::Channel& channel) noexcept;
  virtual void on_master_heartbeat_resumed(can::Channel& channel) noexcept;

  // ---- The profile's objects over SDO ------------------------------------------------------
  // Called for the dictionary's integer entries outside 0x1000..0x1FFF. The SDO server has
  // checked the access, the length and the entry's range before a write; the value is the
  // type's own (sign extended for integerN).

  /// The current value; false if the object has none of its own (the dictionary's default is
  /// served: a constant).
  [[nodiscard]] virtual bool read_profile_object(canopen::SdoMultiplexer multiplexer,
                                                 std::int64_t& value) const noexcept;
  /// Stores a value; returns 0 or the SDO abort code refusing it (e.g. kSdoAbortDeviceState).
  /// `channel` is the one the request came on (for an EMCY the write causes).
  [[nodiscard]] virtual std::uint32_t write_profile_object(canopen::SdoMultiplexer multiplexer,
                                                           std::int64_t value,
                                                           can::Channel& channel) noexcept;

  // ---- Faults and EMCY ----------------------------------------------------------------------
  // A *fault* is a condition that persists: raise_fault() sends its EMCY once (error register
  // with the fault's bits and "generic"), clear_fault() removes it, and the last one removed
  // sends EMCY 0x0000 with error register 0. An *event* (a SYNC gap, a refused tare, a bad RPDO)
  // is a single EMCY carrying the current error register, which is 0 unless a fault is active:
  // so a receiver tells the two apart by the error register alone.

  /// True if this call added the fault (false: it was active already, or the table is full).
  bool raise_fault(const HardwareFault& fault, can::Channel& channel) noexcept;
  void clear_fault(std::uint16_t emcy_code, can::Channel& channel) noexcept;
  void clear_all_faults(can::Channel& channel) noexcept;
  void signal_event(std::uint16_t emcy_code, const std::array<std::uint8_t, 5>& manufacturer,
                    can::Channel& channel) noexcept;
  [[nodiscard]] bool any_fault_active() const noexcept { return active_fault_count_ != 0; }
  [[nodiscard]] bool master_heartbeat_alive() const noexcept;

  /// Sends a frame, counting a failure (the cycle goes on without it).
  void send(const can::Frame& frame, can::Channel& channel) noexcept;
  void count_malformed() noexcept { ++counters_.malformed_frames; }
  [[nodiscard]] const NodeConfig& config() const noexcept { return config_; }

 private:
  void boot(std::chrono::microseconds now, can::Channel& channel) noexcept;
  void send_emcy(std::uint16_t code, std::uint8_t error_register_bits,
                 const std::array<std::uint8_t, 5>& manufacturer, can::Channel& channel) noexcept;
  void handle_nmt(const can::Frame& frame, std::chrono::microseconds now, can::Channel& channel) noexcept;
  void handle_sync(const can::Frame& frame, std::chrono::microseconds now, can::Channel& channel) noexcept;
  void handle_sdo(const can::Frame& frame, std::chrono::microseconds now, can::Channel& channel) noexcept;
  void enter(canopen::NmtState next, can::Channel& channel) noexcept;
  /// Restores the communication objects to the node's configuration (NMT reset communication).
  void reset_communication() noexcept;
  void configure_master_consumer() noexcept;

  // The object dictionary as the SDO server reads and writes it.
  std::uint32_t read_object(canopen::SdoMultiplexer multiplexer, std::span<std::uint8_t> out,
                            std::uint32_t& length) noexcept;
  std::uint32_t write_object(canopen::SdoMultiplexer multiplexer, std::span<const std::uint8_t> value) noexcept;
  /// Communication objects with a value of their own; false: serve the dictionary's default.
  bool read_communication_object(canopen::SdoMultiplexer multiplexer, std::int64_t& value) const noexcept;
  std::uint32_t write_communication_object(canopen::SdoMultiplexer multiplexer, std::int64_t value) noexcept;

  class ServedDictionary final : public canopen::ObjectDictionary {
   public:
    explicit ServedDictionary(DeviceNode& node);
    [[nodiscard]] std::uint32_t find(canopen::SdoMultiplexer multiplexer,
                                     canopen::SdoEntry& entry) const noexcept override;
    [[nodiscard]] std::uint32_t read(canopen::SdoMultiplexer multiplexer, std::span<std::uint8_t> out,
                                     std::uint32_t& length) noexcept override {
      return node_->read_object(multiplexer, out, length);
    }
    [[nodiscard]] std::uint32_t write(canopen::SdoMultiplexer multiplexer,
                                      std::span<const std::uint8_t> value) noexcept override {
      return node_->write_object(multiplexer, value);
    }
    [[nodiscard]] std::uint32_t largest_entry_size() const noexcept override { return largest_; }

   private:
    DeviceNode* node_;
    std::uint32_t largest_{4};
  };

  struct ActiveFault {
    std::uint16_t code{0};
    std::uint8_t error_register{0};
  };
  static constexpr std::size_t kMaxActiveFaults = 8;

  /// As built: what NMT reset communication returns to.
  NodeConfig initial_config_{};
  /// In force (the SDO-writable parts changed by SDO).
  NodeConfig config_{};
  canopen::DeviceProfile profile_{canopen::DeviceProfile::joint_controller};
  const canopen::DeviceDictionary* dictionary_{nullptr};
  canopen::DeviceIdentity identity_{};
  canopen::NmtState nmt_state_{canopen::NmtState::boot_up};
  bool boot_up_pending_{true};
  std::chrono::microseconds next_heartbeat_{0};
  canopen::SyncCounterTracker sync_tracker_;
  canopen::HeartbeatConsumer master_heartbeat_;
  bool watch_master_{false};
  std::array<ActiveFault, kMaxActiveFaults> active_faults_{};
  std::size_t active_fault_count_{0};
  /// Object 0x1003: the last EMCY error codes, newest first (low 16 bits the code, high 16
  /// the first two manufacturer bytes).
  std::array<std::uint32_t, 8> error_history_{};
  std::uint8_t error_history_count_{0};
  std::uint8_t last_sync_echo_{0};
  // Declared after everything the served dictionary reads, and in this order: the server sizes
  // its buffer from the dictionary when it is built.
  ServedDictionary served_dictionary_;
  canopen::SdoServer sdo_server_;
  std::chrono::microseconds sdo_last_request_{0};
  /// The channel of the SDO request being handled (write_profile_object's), null otherwise.
  can::Channel* sdo_channel_{nullptr};
  NodeCounters counters_{};
};

}  // namespace handrig::nodes
