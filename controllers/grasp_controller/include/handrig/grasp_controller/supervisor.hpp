#pragma once
// The controller's phases and its reactions to bad conditions (docs/controller.md, "Phases").
//
//   bring_up ──all devices operational──▶ grasping ──squeeze settled──▶ manipulating
//      │                                                                    │ motion ends
//      │ timeout                                                            ▼
//      └──────────────▶ fault ◀── device lost / in fault, N infeasible,── holding ──release──▶ releasing ──▶ done
//                                  grasp lost (grasping to holding)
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

namespace handrig::grasp_controller {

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
  grasp_lost,            ///< a finger's contact measured lost for grasp_lost_after_s (ContactEvidence)
};

[[nodiscard]] constexpr const char* to_string(FaultCause cause) noexcept {
  switch (cause) {
    case FaultCause::none: return "none";
    case FaultCause::device_lost: return "device_lost";
    case FaultCause::device_fault: return "device_fault";
    case FaultCause::optimizer_infeasible: return "optimizer_infeasible";
    case FaultCause::optimizer_unsolved: return "optimizer_unsolved";
    case FaultCause::bring_up_timeout: return "bring_up_timeout";
    case FaultCause::grasp_lost: return "grasp_lost";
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
  /// How long a finger's contact must be measured lost, without a break, before the grasp counts
  /// as lost [s] (in grasping, manipulating and holding: the fingers start on the object, and the
  /// release lets it go on purpose). Long enough to ride out a tactile scan period (10 ms) and a
  /// bad reading, short enough to stop the motion within tens of ms of the contact's loss.
  double grasp_lost_after_s{0.02};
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

/// What one finger measures of its contact this cycle (GraspController fills it from the law's
/// last output; docs/controller.md, "Grasp lost"). Each is evidence on its own: a slipping object
/// can leave the pad while still pressing on it, or keep the pad covered while the force goes.
struct ContactEvidence {
  bool tactile_empty{false};  ///< a valid tactile scan shows no contact on the pad
  bool force_low{false};      ///< a usable F/T reading's normal force far below the desired one
  bool gap_open{false};       ///< kinematics: the fingertip farther from the object's surface than max_gap_m
  [[nodiscard]] constexpr bool any() const noexcept { return tactile_empty || force_low || gap_open; }
};

/// "tactile+force+gap", the evidence present joined by '+'; "none" when there is none.
[[nodiscard]] constexpr const char* to_string(ContactEvidence e) noexcept {
  constexpr const char* kNames[8]{"none",      "tactile",     "force",     "tactile+force",
                                  "gap",       "tactile+gap", "force+gap", "tactile+force+gap"};
  return kNames[(e.tactile_empty ? 1 : 0) + (e.force_low ? 2 : 0) + (e.gap_open ? 4 : 0)];
}

struct SupervisorInputs {
  double time_s{0.0};  ///< the controller's time [s] (monotonic; lockstep: cycles x period)
  std::array<FingerHealth, kSupervisedFingers> fingers{};
  std::array<ContactEvidence, kSupervisedFingers> contacts{};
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
  /// grasp_lost: what that finger measured in the cycle that tipped it.
  ContactEvidence lost_evidence{};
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
  std::uint64_t contact_doubt_cycles{0};  ///< finger-cycles with some ContactEvidence (checked phases)
  int consecutive_inadmissible{0};
};

class Supervisor {
 public:
  /// Throws std::invalid_argument for a negative duration, a non-positive infeasible limit or
  /// grasp_lost_after_s.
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
  ContactEvidence lost_evidence_{};
  std::array<bool, kSupervisedFingers> finger_usable_{true, true, true};
  /// Since when each finger's contact has been measured lost [s]; negative: it is not.
  std::array<double, kSupervisedFingers> contact_doubted_since_s_{-1.0, -1.0, -1.0};
  SupervisorCounters counters_{};
};

}  // namespace handrig::grasp_controller
