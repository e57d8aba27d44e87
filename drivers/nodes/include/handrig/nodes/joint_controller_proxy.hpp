#pragma once
// The controller's side of a joint controller: bring-up through the CiA 402 sequence (shutdown,
// switch on, enable operation, one step per cycle as the statusword confirms each), the cyclic
// set-points, fault reset, and the feedback with its time stamp.
//
// In operation enabled the RPDO goes out only in a cycle in which the controller commanded
// (command_positions / command_velocities): a stalled control law then trips the drive's RPDO
// watchdog, which is the point of it. A drive that leaves operation enabled by itself (quick
// stop, fault) is not re-enabled behind the controller's back: enable() must be called again.
//
// The feedback echoes the counter of the SYNC it was sampled at. Only the feedback echoing the
// current cycle's SYNC is fresh; one echoing an earlier SYNC is late (ProxyCounters::late_frames)
// and, if still newer than the reading, updates its values with its own old stamp and
// fresh = false. So a late frame and the on-time one in the same cycle are told apart, and the
// on-time one wins whichever comes first.

#include <array>
#include <cstdint>

#include "handrig/canopen/cia402.hpp"
#include "handrig/canopen/joint_controller.hpp"
#include "handrig/nodes/device_proxy.hpp"
#include "handrig/nodes/hardware.hpp"

namespace handrig::nodes {

struct JointReading {
  canopen::JointFeedback feedback{};  ///< decoded values, units as in canopen::JointFeedback
  canopen::DriveState drive_state{canopen::DriveState::not_ready_to_switch_on};
  ReadingStamp stamp{};
};

class JointControllerProxy final : public DeviceProxy {
 public:
  explicit JointControllerProxy(const ProxyConfig& config);

  /// Bring the device to operational: NMT start (through BusMaster), then the CiA 402 sequence.
  void enable() noexcept;
  /// Back to ready to switch on (shutdown); the node stays NMT operational.
  void disable() noexcept;
  /// Leave the fault state: sends controlword 0x0000 then 0x0080 (the rising edge), one per
  /// cycle. The drive refuses it while the cause persists.
  void fault_reset() noexcept;

  /// This cycle's set-points in cyclic synchronous position [rad], |q| <= 10 rad.
  void command_positions(const JointArray& position_rad) noexcept;
  /// This cycle's set-points in cyclic synchronous velocity [rad/s], |qd| <= 20 rad/s.
  void command_velocities(const JointArray& velocity_rad_per_s) noexcept;

  void write_commands(std::chrono::microseconds now, can::Channel& channel) noexcept override;

  [[nodiscard]] const JointReading& reading() const noexcept { return reading_; }
  /// The reading answering the current SYNC has come (reading().stamp.fresh).
  [[nodiscard]] bool delivered() const noexcept override { return reading_.stamp.fresh; }
  /// The drive state from the last statusword received.
  [[nodiscard]] canopen::DriveState drive_state() const noexcept { return reading_.drive_state; }
  [[nodiscard]] bool enable_wanted() const noexcept { return enable_wanted_; }
  /// Commands that could not be encoded (a set-point outside its range): not sent, counted.
  [[nodiscard]] std::uint64_t refused_commands() const noexcept { return refused_commands_; }

 protected:
  void on_process_data(const can::Frame& frame, canopen::MessageKind kind,
                       std::chrono::microseconds received_at) noexcept override;
  void on_cycle_begin(std::chrono::microseconds now) noexcept override;
  void on_device_reset() noexcept override;
  [[nodiscard]] bool application_ready() const noexcept override;
  [[nodiscard]] bool application_fault() const noexcept override;

 private:
  enum class ResetPhase : std::uint8_t { idle, send_low, send_high };

  /// Makes `feedback` the reading, sampled in cycle `cycle` (cycle_number() numbering).
  void take(const canopen::JointFeedback& feedback, canopen::DriveState drive_state,
            std::chrono::microseconds received_at, std::uint64_t cycle, bool fresh) noexcept;

  JointReading reading_{};
  bool feedback_seen_{false};
  std::uint64_t reading_cycle_{0};  // the cycle whose SYNC the reading answers
  can::Frame first_frame_of_cycle_{};
  bool on_time_this_cycle_{false};  // a frame echoing this cycle's SYNC was taken
  bool ambiguous_this_cycle_{false};
  bool enable_wanted_{false};
  bool disable_wanted_{false};
  ResetPhase reset_phase_{ResetPhase::idle};
  bool commanded_this_cycle_{false};
  canopen::JointCommand command_{};
  std::uint64_t refused_commands_{0};
};

}  // namespace handrig::nodes
