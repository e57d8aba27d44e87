#pragma once
// The controller's phases and its reactions to bad conditions (docs/controller.md, "Phases").
//
//   bring_up ──all devices operational──▶ grasping ──squeeze settled──▶ manipulating
//      │                                                                    │ motion ends
//      │ timeout                                                            ▼
//      └──────────────▶ fault ◀── device lost / in fault, N infeasible ── holding ──release──▶ releasing ──▶ done
//
// In fault the motion stops where it is (the trajectory's clock freezes, the object's desired
// twist is zero), every finger whose devices are still healthy keeps regulating its last
// admissible force, and a finger with a lost or faulted device is sent nothing (its drive's RPDO
// watchdog stops it). Fault is left only by a new run: a controller that lost a finger mid-lift
// must not resume on its own.
//
// Pure logic: no clock (time is passed in), no I/O, no allocation.

#include <array>
#include <cstddef>
#include <cstdint>

namespace handrig::control {

inline constexpr std::size_t kSupervisedFingers{3};

enum class Phase : std::uint8_t {
  bring_up,      ///< devices to operational; no motion commands
  grasping,      ///< the first grasp at a safe squeeze; object trajectory not started
  manipulating,  ///< the object follows its trajectory
  holding,       ///< the trajectory ended: the object is held where it is
  releasing,     ///< the squeeze is ramped down
  done,          ///< released; nothing is commanded
  fault,         ///< see the file comment
};

[[nodiscard]] constexpr const char* to_string(Phase phase) noexcept {
  switch (phase) {
    case Phase::bring_up: return "bring_up";
    case Phase::grasping: return "grasping";
    case Phase::manipulating: return "manipulating";
    case Phase::holding: return "holding";
    case Phase::releasing: return "releasing";
    case Phase::done: return "done";
    case Phase::fault: return "fault";
  }
  return "invalid";
}

enum class FaultCause : std::uint8_t {
  none,
  device_lost,           ///< a device's heartbeat timed out
  device_fault,          ///< a device reported a fault (EMCY / drive fault)
  optimizer_infeasible,  ///< too many consecutive cycles without an admissible force, the last
                         ///< of them proven infeasible by the optimizer
  optimizer_unsolved,    ///< as above, the last of them unsolved: the per-cycle iteration budget
                         ///< ran out, or the optimizer failed to certify an answer
  bring_up_timeout,      ///< not every device became operational in time
};

[[nodiscard]] constexpr const char* to_string(FaultCause cause) noexcept {
  switch (cause) {
    case FaultCause::none: return "none";
    case FaultCause::device_lost: return "device_lost";
    case FaultCause::device_fault: return "device_fault";
    case FaultCause::optimizer_infeasible: return "optimizer_infeasible";
    case FaultCause::optimizer_unsolved: return "optimizer_unsolved";
    case FaultCause::bring_up_timeout: return "bring_up_timeout";
  }
  return "invalid";
}

struct SupervisorConfig {
  double bring_up_timeout_s{5.0};
  /// Time spent at the safe squeeze before the object starts moving [s].
  double grasp_settle_s{0.5};
  /// Duration of the object's trajectory [s] (its clock runs in manipulating only).
  double motion_duration_s{10.0};
  /// Time held after the motion before releasing [s]; negative: hold until told to release.
  double hold_s{0.5};
  double release_s{0.5};
  /// Consecutive cycles without an admissible optimal force before fault.
  int max_consecutive_inadmissible{50};
};

/// What the optimizer said this cycle, as the supervisor needs it.
enum class OptimizerOutcome : std::uint8_t {
  admissible,  ///< certified optimal forces
  infeasible,  ///< proven: no admissible force exerts the wrench
  unsolved,    ///< no certified answer: iteration budget spent, numerical failure, bad input
};

/// What one finger's devices (joint controller, F/T sensor, tactile array) are doing.
struct FingerHealth {
  bool operational{false};  ///< all three devices operational
  bool lost{false};         ///< any of them lost (heartbeat timeout)
  bool faulted{false};      ///< any of them reports a fault
};

struct SupervisorInputs {
  double time_s{0.0};  ///< the controller's time [s] (monotonic; lockstep: cycles x period)
  std::array<FingerHealth, kSupervisedFingers> fingers{};
  /// This cycle's optimizer verdict.
  OptimizerOutcome optimizer{OptimizerOutcome::admissible};
  /// The operator asks for a release (ends holding when hold_s < 0).
  bool release_requested{false};
};

/// What the control law must do this cycle.
struct SupervisorDecision {
  Phase phase{Phase::bring_up};
  FaultCause cause{FaultCause::none};
  /// Index of the finger the fault is about, or -1.
  int fault_finger{-1};
  /// The trajectory's clock [s]: 0 before manipulating, frozen in fault, motion_duration_s after.
  double trajectory_time_s{0.0};
  /// Fingers that get commands this cycle.
  std::array<bool, kSupervisedFingers> command_finger{};
  /// Use the last admissible desired forces instead of this cycle's optimizer result.
  bool hold_last_admissible_forces{false};
  /// Scale of the desired forces in [0, 1]: ramps to 0 while releasing.
  double squeeze_scale{1.0};
  /// The phase changed in this cycle (for the events log).
  bool phase_changed{false};
};

struct SupervisorCounters {
  std::uint64_t infeasible_cycles{0};  ///< cycles whose optimizer proved the grasp infeasible
  std::uint64_t unsolved_cycles{0};    ///< cycles whose optimizer gave no certified answer
  int consecutive_inadmissible{0};
};

class Supervisor {
 public:
  /// Throws std::invalid_argument for a negative duration or a non-positive infeasible limit.
  explicit Supervisor(const SupervisorConfig& config);

  /// One cycle. Never throws, never allocates.
  [[nodiscard]] SupervisorDecision step(const SupervisorInputs& inputs) noexcept;

  [[nodiscard]] Phase phase() const noexcept { return phase_; }
  [[nodiscard]] const SupervisorCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const SupervisorConfig& config() const noexcept { return config_; }

 private:
  void enter(Phase next, double time_s) noexcept;

  SupervisorConfig config_{};
  Phase phase_{Phase::bring_up};
  double phase_started_s_{0.0};
  bool started_{false};
  double trajectory_time_s_{0.0};
  FaultCause cause_{FaultCause::none};
  int fault_finger_{-1};
  std::array<bool, kSupervisedFingers> finger_usable_{true, true, true};
  SupervisorCounters counters_{};
};

}  // namespace handrig::control
