#include "handrig/grasp_controller/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace handrig::grasp_controller {

Supervisor::Supervisor(const SupervisorConfig& config) : config_{config} {
  const auto non_negative = [](double value, const char* name) {
    if (!(value >= 0.0) || !std::isfinite(value))
      throw std::invalid_argument{std::string{"SupervisorConfig: "} + name + " must be finite and >= 0"};
  };
  non_negative(config.bring_up_timeout_s, "bring_up_timeout_s");
  non_negative(config.grasp_settle_s, "grasp_settle_s");
  non_negative(config.motion_duration_s, "motion_duration_s");
  non_negative(config.release_s, "release_s");
  if (!std::isfinite(config.hold_s)) throw std::invalid_argument{"SupervisorConfig: hold_s must be finite"};
  if (!(config.grasp_lost_after_s > 0.0) || !std::isfinite(config.grasp_lost_after_s))
    throw std::invalid_argument{"SupervisorConfig: grasp_lost_after_s must be finite and > 0"};
  if (config.max_consecutive_inadmissible <= 0)
    throw std::invalid_argument{"SupervisorConfig: max_consecutive_inadmissible must be > 0"};
}

void Supervisor::enter(Phase next, double time_s) noexcept {
  phase_ = next;
  phase_started_s_ = time_s;
}

SupervisorDecision Supervisor::step(const SupervisorInputs& in) noexcept {
  SupervisorDecision out{};
  const Phase before{phase_};
  if (!started_) {
    started_ = true;
    phase_started_s_ = in.time_s;
  }
  const double in_phase_s{in.time_s - phase_started_s_};

  // Once the grasp exists, a device that goes away is a fault; during bring-up it is only a
  // device that is not ready yet, and the bring-up timeout covers it.
  const bool grasp_exists{phase_ != Phase::bring_up && phase_ != Phase::done};
  if (grasp_exists) {
    for (std::size_t f{0}; f < kSupervisedFingers; ++f) {
      const FingerHealth& health{in.fingers[f]};
      if (!finger_usable_[f] || !(health.lost || health.faulted)) continue;
      finger_usable_[f] = false;
      if (phase_ != Phase::fault) {
        cause_ = health.lost ? FaultCause::device_lost : FaultCause::device_fault;
        fault_finger_ = static_cast<int>(f);
        enter(Phase::fault, in.time_s);
      }
    }
  }

  // A grasp that is lost shows in what the fingers measure before the optimizer can tell (it
  // sees only the contacts the law estimates); checked wherever a squeeze is meant to be held:
  // from the first grasp (the fingers start on the object) to the release.
  const bool grasp_held{phase_ == Phase::grasping || phase_ == Phase::manipulating || phase_ == Phase::holding};
  for (std::size_t f{0}; f < kSupervisedFingers; ++f) {
    const ContactEvidence& evidence{in.contacts[f]};
    if (!grasp_held || !finger_usable_[f] || !evidence.any()) {
      contact_doubted_since_s_[f] = -1.0;
      continue;
    }
    ++counters_.contact_doubt_cycles;
    if (contact_doubted_since_s_[f] < 0.0) contact_doubted_since_s_[f] = in.time_s;
    // Cycle times are sums of periods: a nanosecond absorbs their rounding.
    constexpr double kTimeRoundingS{1e-9};
    if (phase_ != Phase::fault &&
        in.time_s - contact_doubted_since_s_[f] >= config_.grasp_lost_after_s - kTimeRoundingS) {
      cause_ = FaultCause::grasp_lost;
      fault_finger_ = static_cast<int>(f);
      lost_evidence_ = evidence;
      enter(Phase::fault, in.time_s);
    }
  }

  bool hold_forces{phase_ == Phase::fault};
  if (grasp_exists) {
    if (in.optimizer == OptimizerOutcome::admissible) {
      counters_.consecutive_inadmissible = 0;
    } else {
      const bool infeasible{in.optimizer == OptimizerOutcome::infeasible};
      ++(infeasible ? counters_.infeasible_cycles : counters_.unsolved_cycles);
      ++counters_.consecutive_inadmissible;
      hold_forces = true;
      if (phase_ != Phase::fault && counters_.consecutive_inadmissible >= config_.max_consecutive_inadmissible) {
        // The verdict of the cycle that tipped it: a grasp the optimizer proved infeasible is
        // another matter than a budget that ran out on a heavy object.
        cause_ = infeasible ? FaultCause::optimizer_infeasible : FaultCause::optimizer_unsolved;
        fault_finger_ = -1;
        enter(Phase::fault, in.time_s);
      }
    }
  }

  switch (phase_) {
    case Phase::bring_up: {
      const bool all_operational{std::all_of(in.fingers.begin(), in.fingers.end(),
                                             [](const FingerHealth& h) { return h.operational; })};
      if (all_operational) {
        enter(Phase::grasping, in.time_s);
      } else if (in_phase_s >= config_.bring_up_timeout_s) {
        cause_ = FaultCause::bring_up_timeout;
        fault_finger_ = -1;
        enter(Phase::fault, in.time_s);
      }
      break;
    }
    case Phase::grasping:
      if (in_phase_s >= config_.grasp_settle_s) enter(Phase::manipulating, in.time_s);
      break;
    case Phase::manipulating:
      trajectory_time_s_ = std::min(in_phase_s, config_.motion_duration_s);
      if (in_phase_s >= config_.motion_duration_s) enter(Phase::holding, in.time_s);
      break;
    case Phase::holding:
      if (in.release_requested || (config_.hold_s >= 0.0 && in_phase_s >= config_.hold_s))
        enter(Phase::releasing, in.time_s);
      break;
    case Phase::releasing:
      if (in.time_s - phase_started_s_ >= config_.release_s) enter(Phase::done, in.time_s);
      break;
    case Phase::done:
    case Phase::fault:
      break;
  }

  out.phase = phase_;
  out.cause = cause_;
  out.fault_finger = fault_finger_;
  out.lost_evidence = lost_evidence_;
  out.trajectory_time_s = trajectory_time_s_;
  out.hold_last_admissible_forces = hold_forces && phase_ != Phase::bring_up && phase_ != Phase::done;
  const bool commanding{phase_ != Phase::bring_up && phase_ != Phase::done};
  for (std::size_t f{0}; f < kSupervisedFingers; ++f) out.command_finger[f] = commanding && finger_usable_[f];
  if (phase_ == Phase::releasing) {
    out.squeeze_scale = config_.release_s > 0.0
                            ? std::clamp(1.0 - (in.time_s - phase_started_s_) / config_.release_s, 0.0, 1.0)
                            : 0.0;
  } else if (phase_ == Phase::done) {
    out.squeeze_scale = 0.0;
  }
  out.phase_changed = phase_ != before;
  return out;
}

}  // namespace handrig::grasp_controller
