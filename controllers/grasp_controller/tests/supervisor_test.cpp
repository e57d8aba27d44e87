#include "handrig/grasp_controller/supervisor.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace handrig::grasp_controller {
namespace {

constexpr double kPeriod{1e-3};

SupervisorInputs healthy(double t) {
  SupervisorInputs in{};
  in.time_s = t;
  for (FingerHealth& f : in.fingers) f.operational = true;
  return in;
}

SupervisorConfig short_run() {
  SupervisorConfig c{};
  c.bring_up_timeout_s = 0.1;
  c.grasp_settle_s = 0.05;
  c.motion_duration_s = 0.2;
  c.hold_s = 0.05;
  c.release_s = 0.04;
  c.max_consecutive_inadmissible = 5;
  return c;
}

// Runs healthy cycles from t0 until the phase is `target` and returns the time it was entered.
double run_until(Supervisor& s, Phase target, double& t, double t_max) {
  for (; t < t_max; t += kPeriod) {
    const SupervisorDecision d{s.step(healthy(t))};
    if (d.phase == target) return t;
  }
  return -1.0;
}

TEST(Supervisor, HealthyRun_GoesThroughEveryPhaseAtTheConfiguredTimes) {
  Supervisor s{short_run()};
  double t{0.0};
  // All devices are operational at once: grasping from the first cycle.
  EXPECT_NEAR(run_until(s, Phase::grasping, t, 1.0), 0.0, 1e-12);
  // Settle 0.05 s, motion 0.2 s, hold 0.05 s, release 0.04 s (times by hand from the config).
  EXPECT_NEAR(run_until(s, Phase::manipulating, t, 1.0), 0.05, kPeriod / 2);
  EXPECT_NEAR(run_until(s, Phase::holding, t, 1.0), 0.25, kPeriod / 2);
  EXPECT_NEAR(run_until(s, Phase::releasing, t, 1.0), 0.30, kPeriod / 2);
  EXPECT_NEAR(run_until(s, Phase::done, t, 1.0), 0.34, kPeriod / 2);
}

TEST(Supervisor, Manipulating_TrajectoryClockRunsFromZeroToTheMotionDuration) {
  Supervisor s{short_run()};
  EXPECT_DOUBLE_EQ(s.step(healthy(0.0)).trajectory_time_s, 0.0);
  EXPECT_DOUBLE_EQ(s.step(healthy(0.05)).trajectory_time_s, 0.0);  // enters manipulating
  EXPECT_NEAR(s.step(healthy(0.15)).trajectory_time_s, 0.10, 1e-12);
  EXPECT_NEAR(s.step(healthy(0.26)).trajectory_time_s, 0.20, 1e-12);  // clamped, holding
  EXPECT_EQ(s.phase(), Phase::holding);
}

TEST(Supervisor, Releasing_SqueezeRampsLinearlyToZero) {
  Supervisor s{short_run()};
  double t{0.0};
  const double start{run_until(s, Phase::releasing, t, 1.0)};
  ASSERT_GT(start, 0.0);
  EXPECT_NEAR(s.step(healthy(start + 0.01)).squeeze_scale, 0.75, 1e-9);
  EXPECT_NEAR(s.step(healthy(start + 0.03)).squeeze_scale, 0.25, 1e-9);
  const SupervisorDecision done{s.step(healthy(start + 0.041))};
  EXPECT_EQ(done.phase, Phase::done);
  EXPECT_DOUBLE_EQ(done.squeeze_scale, 0.0);
  for (bool commanded : done.command_finger) EXPECT_FALSE(commanded);
}

TEST(Supervisor, BringUp_DeviceNeverOperational_FaultsAfterTheTimeout) {
  Supervisor s{short_run()};
  SupervisorInputs in{healthy(0.0)};
  in.fingers[1].operational = false;
  SupervisorDecision d{};
  for (double t{0.0}; t < 0.0995; t += kPeriod) {
    in.time_s = t;
    d = s.step(in);
    ASSERT_EQ(d.phase, Phase::bring_up);
    for (bool commanded : d.command_finger) EXPECT_FALSE(commanded);
  }
  in.time_s = 0.1;
  d = s.step(in);
  EXPECT_EQ(d.phase, Phase::fault);
  EXPECT_EQ(d.cause, FaultCause::bring_up_timeout);
  EXPECT_TRUE(d.phase_changed);
}

TEST(Supervisor, DeviceLostMidMotion_StopsTheMotionAndKeepsTheOtherFingersCommanded) {
  Supervisor s{short_run()};
  double t{0.0};
  ASSERT_GT(run_until(s, Phase::manipulating, t, 1.0), 0.0);
  SupervisorDecision d{s.step(healthy(0.12))};
  const double frozen{d.trajectory_time_s};
  EXPECT_NEAR(frozen, 0.07, 1e-12);

  SupervisorInputs in{healthy(0.121)};
  in.fingers[2].lost = true;
  in.fingers[2].operational = false;
  d = s.step(in);
  EXPECT_EQ(d.phase, Phase::fault);
  EXPECT_EQ(d.cause, FaultCause::device_lost);
  EXPECT_EQ(d.fault_finger, 2);
  EXPECT_TRUE(d.hold_last_admissible_forces);
  EXPECT_TRUE(d.command_finger[0]);
  EXPECT_TRUE(d.command_finger[1]);
  EXPECT_FALSE(d.command_finger[2]);
  // Later cycles: the trajectory clock stays frozen, the fault is not left even if the device
  // comes back, and the lost finger stays uncommanded.
  for (double tt{0.122}; tt < 0.5; tt += kPeriod) d = s.step(healthy(tt));
  EXPECT_EQ(d.phase, Phase::fault);
  EXPECT_DOUBLE_EQ(d.trajectory_time_s, frozen);
  EXPECT_FALSE(d.command_finger[2]);
}

TEST(Supervisor, SecondDeviceFaultInFault_AlsoStopsCommandingThatFinger) {
  Supervisor s{short_run()};
  double t{0.0};
  ASSERT_GT(run_until(s, Phase::manipulating, t, 1.0), 0.0);
  SupervisorInputs in{healthy(0.1)};
  in.fingers[0].faulted = true;
  SupervisorDecision d{s.step(in)};
  EXPECT_EQ(d.cause, FaultCause::device_fault);
  EXPECT_EQ(d.fault_finger, 0);
  in.time_s = 0.101;
  in.fingers[1].lost = true;
  d = s.step(in);
  EXPECT_EQ(d.cause, FaultCause::device_fault);  // the first cause is kept
  EXPECT_FALSE(d.command_finger[0]);
  EXPECT_FALSE(d.command_finger[1]);
  EXPECT_TRUE(d.command_finger[2]);
}

TEST(Supervisor, InfeasibleCycles_HoldForcesAndFaultOnlyAfterNConsecutive) {
  Supervisor s{short_run()};  // N = 5
  double t{0.0};
  ASSERT_GT(run_until(s, Phase::manipulating, t, 1.0), 0.0);
  SupervisorInputs in{healthy(0.06)};
  in.optimizer = OptimizerOutcome::infeasible;
  for (int i{0}; i < 4; ++i) {
    in.time_s += kPeriod;
    const SupervisorDecision d{s.step(in)};
    EXPECT_EQ(d.phase, Phase::manipulating) << i;
    EXPECT_TRUE(d.hold_last_admissible_forces);
  }
  // One admissible cycle resets the run of infeasible ones.
  in.optimizer = OptimizerOutcome::admissible;
  in.time_s += kPeriod;
  EXPECT_FALSE(s.step(in).hold_last_admissible_forces);
  in.optimizer = OptimizerOutcome::infeasible;
  SupervisorDecision d{};
  for (int i{0}; i < 5; ++i) {
    in.time_s += kPeriod;
    d = s.step(in);
  }
  EXPECT_EQ(d.phase, Phase::fault);
  EXPECT_EQ(d.cause, FaultCause::optimizer_infeasible);
  EXPECT_EQ(s.counters().infeasible_cycles, 9U);
}

// A budget that runs out (or any unsolved verdict) is named as such, never as infeasibility:
// the 1000 kg object ended "optimizer_infeasible" with infeasible_cycles at 0.
TEST(Supervisor, UnsolvedCycles_FaultNamesThemAndCountsThemApart) {
  Supervisor s{short_run()};  // N = 5
  double t{0.0};
  ASSERT_GT(run_until(s, Phase::manipulating, t, 1.0), 0.0);
  SupervisorInputs in{healthy(0.06)};
  in.optimizer = OptimizerOutcome::unsolved;
  SupervisorDecision d{};
  for (int i{0}; i < 5; ++i) {
    in.time_s += kPeriod;
    d = s.step(in);
    EXPECT_TRUE(d.hold_last_admissible_forces);
  }
  EXPECT_EQ(d.phase, Phase::fault);
  EXPECT_EQ(d.cause, FaultCause::optimizer_unsolved);
  EXPECT_STREQ(to_string(d.cause), "optimizer_unsolved");
  EXPECT_EQ(s.counters().unsolved_cycles, 5U);
  EXPECT_EQ(s.counters().infeasible_cycles, 0U);
}

TEST(Supervisor, NegativeHold_HoldsUntilReleaseIsRequested) {
  SupervisorConfig c{short_run()};
  c.hold_s = -1.0;
  Supervisor s{c};
  double t{0.0};
  ASSERT_GT(run_until(s, Phase::holding, t, 1.0), 0.0);
  EXPECT_EQ(s.step(healthy(5.0)).phase, Phase::holding);
  SupervisorInputs in{healthy(5.001)};
  in.release_requested = true;
  EXPECT_EQ(s.step(in).phase, Phase::releasing);
}

// grasp_lost_after_s = 0.02 (the default): a finger's evidence must hold 20 ms without a break.
// Times by hand: evidence from t = 0.100 on (manipulating since 0.05); fault in the first cycle
// with t - 0.100 >= 0.02, i.e. at 0.120.
TEST(Supervisor, ContactLostForTheConfiguredTime_FaultsGraspLostNamingFingerAndEvidence) {
  Supervisor s{short_run()};
  double t{0.0};
  ASSERT_GT(run_until(s, Phase::manipulating, t, 1.0), 0.0);
  SupervisorDecision d{};
  double fault_at{-1.0};
  for (t = 0.1; t < 0.2 && fault_at < 0.0; t += kPeriod) {
    SupervisorInputs in{healthy(t)};
    in.contacts[1].tactile_empty = true;
    in.contacts[1].force_low = t > 0.11;
    d = s.step(in);
    if (d.phase == Phase::fault) fault_at = t;
  }
  EXPECT_NEAR(fault_at, 0.120, kPeriod / 2);
  EXPECT_EQ(d.cause, FaultCause::grasp_lost);
  EXPECT_STREQ(to_string(d.cause), "grasp_lost");
  EXPECT_EQ(d.fault_finger, 1);
  EXPECT_TRUE(d.lost_evidence.tactile_empty);
  EXPECT_TRUE(d.lost_evidence.force_low);
  EXPECT_FALSE(d.lost_evidence.gap_open);
  // The motion stops; the other fingers keep their last admissible forces.
  EXPECT_TRUE(d.hold_last_admissible_forces);
  EXPECT_EQ(s.counters().contact_doubt_cycles, 21U);
}

TEST(Supervisor, ContactEvidenceThatBreaksOff_OrOutsideTheHeldPhases_IsNoFault) {
  Supervisor s{short_run()};
  double t{0.0};
  // Bring-up: no grasp yet (a device not operational), pads empty for 50 ms.
  for (; t < 0.05; t += kPeriod) {
    SupervisorInputs in{healthy(t)};
    in.fingers[2].operational = false;
    in.contacts[0].gap_open = true;
    EXPECT_EQ(s.step(in).phase, Phase::bring_up) << "at " << t;
  }
  // Grasping and manipulating: 19 ms of evidence, one clean cycle, 19 ms again: never 20 ms in a row.
  for (int k{0}; k < 300; ++k, t += kPeriod) {
    SupervisorInputs in{healthy(t)};
    in.contacts[2].force_low = k % 20 != 19;
    EXPECT_NE(s.step(in).phase, Phase::fault) << "at " << t;
  }
  // Releasing and done: let go on purpose.
  for (; t < 1.0; t += kPeriod) {
    SupervisorInputs in{healthy(t)};
    if (s.phase() == Phase::releasing || s.phase() == Phase::done) in.contacts[0].tactile_empty = true;
    EXPECT_NE(s.step(in).phase, Phase::fault) << "at " << t;
  }
  EXPECT_EQ(s.phase(), Phase::done);
}

TEST(Supervisor, BadConfiguration_NamesTheField) {
  SupervisorConfig c{};
  c.grasp_settle_s = -1.0;
  try {
    Supervisor s{c};
    FAIL() << "accepted a negative settle time";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string{e.what()}.find("grasp_settle_s"), std::string::npos);
  }
  c = SupervisorConfig{};
  c.max_consecutive_inadmissible = 0;
  EXPECT_THROW(Supervisor{c}, std::invalid_argument);
  c = SupervisorConfig{};
  c.grasp_lost_after_s = 0.0;
  EXPECT_THROW(Supervisor{c}, std::invalid_argument);
}

}  // namespace
}  // namespace handrig::grasp_controller
