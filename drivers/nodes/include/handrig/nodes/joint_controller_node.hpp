#pragma once
// A finger's joint controller on the bus: DeviceNode plus the CiA 402 drive state machine,
// synchronous RPDO (the command received in cycle k is applied at SYNC k+1), TPDO1 feedback on
// every SYNC (echoing that SYNC's counter), the RPDO watchdog (quick stop after
// `rpdo_timeout_cycles` SYNCs without a command while operation is enabled) and the following
// error window.

#include <cstdint>

#include "handrig/canopen/cia402.hpp"
#include "handrig/canopen/joint_controller.hpp"
#include "handrig/nodes/device_node.hpp"

namespace handrig::nodes {

struct JointControllerNodeConfig {
  NodeConfig node{};
  /// SYNCs without an RPDO, in operation enabled, after which the drive sends EMCY 0x8250 and
  /// quick-stops (docs/protocol.md "SYNC and the cycle": 3).
  std::uint8_t rpdo_timeout_cycles{3};
  /// |following error| above this [rad] in operation enabled faults with EMCY 0x8611 (object
  /// 0x6065, in urad: a whole number of urad up to 0.32767 rad).
  double following_error_window_rad{0.05};
  /// ... once it has stayed above for longer than this (0x6066; 0: at the first SYNC above).
  std::chrono::milliseconds following_error_time_out{0};
};

class JointControllerNode final : public DeviceNode {
 public:
  /// `hardware` must outlive the node. Throws std::invalid_argument for a bad configuration.
  JointControllerNode(const JointControllerNodeConfig& config, JointHardware& hardware);

  [[nodiscard]] canopen::DriveState drive_state() const noexcept { return drive_state_; }
  [[nodiscard]] canopen::OperationMode active_mode() const noexcept { return active_mode_; }
  /// SYNCs in a row without an RPDO (reset by each RPDO).
  [[nodiscard]] std::uint32_t cycles_without_rpdo() const noexcept { return cycles_without_rpdo_; }

 protected:
  void on_sync(const SyncContext& sync, can::Channel& channel) noexcept override;
  void on_receive_pdo(const can::Frame& frame, canopen::MessageKind kind, std::chrono::microseconds now,
                      can::Channel& channel) noexcept override;
  void on_nmt_state_changed(canopen::NmtState from, canopen::NmtState to, can::Channel& channel) noexcept override;
  void on_reset_application() noexcept override;
  void on_master_heartbeat_lost(can::Channel& channel) noexcept override;
  void on_master_heartbeat_resumed(can::Channel& channel) noexcept override;
  [[nodiscard]] bool read_profile_object(canopen::SdoMultiplexer multiplexer,
                                         std::int64_t& value) const noexcept override;
  [[nodiscard]] std::uint32_t write_profile_object(canopen::SdoMultiplexer multiplexer, std::int64_t value,
                                                   can::Channel& channel) noexcept override;

 private:
  /// An SDO write of a set-point or a mode: queued as an RPDO carrying the last command with
  /// that change, so that it takes effect at the next SYNC as the RPDO's do.
  canopen::JointCommand& queued_command() noexcept;
  void apply_pending_command(can::Channel& channel) noexcept;
  void run_command(canopen::DriveCommand command, can::Channel& channel) noexcept;
  void transition_to(canopen::DriveState next) noexcept;
  void detect_fault(const HardwareFault& fault, can::Channel& channel) noexcept;
  /// `sync_counter`: the counter of the SYNC being handled (0: it had none), echoed in byte 3.
  void send_feedback(std::uint8_t sync_counter, can::Channel& channel) noexcept;

  /// As built: NMT reset node returns to it.
  JointControllerNodeConfig initial_config_{};
  /// In force (0x2005, 0x6065 and 0x6066 are writable by SDO).
  JointControllerNodeConfig config_{};
  /// The last command applied at a SYNC (0x607A / 0x60FF read its targets).
  canopen::JointCommand applied_command_{};
  /// The last RPDO received (0x2001 reads its targets).
  canopen::JointCommand received_command_{};
  /// When the following error went above the window in the current run of SYNCs above it.
  std::chrono::microseconds following_error_since_{0};
  bool following_error_above_{false};
  JointHardware* hardware_{nullptr};
  canopen::DriveState drive_state_{canopen::DriveState::not_ready_to_switch_on};
  canopen::OperationMode active_mode_{canopen::OperationMode::none};
  canopen::JointCommand pending_command_{};
  bool command_pending_{false};
  std::uint16_t previous_controlword_{0};
  std::uint32_t cycles_without_rpdo_{0};
  JointSample sample_{};
  HardwareFault hardware_fault_{};
  bool following_error_latched_{false};
};

}  // namespace handrig::nodes
