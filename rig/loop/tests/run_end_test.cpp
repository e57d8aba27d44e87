// The end-of-run rule and the summary's common part, on hand-made decision sequences. Times are
// multiples of 0.25 s (exact in binary), so each expected end is read off the sequence by hand:
// the rule of docs/run-directory.md ("summary.json", `status`).
#include "handrig/rig_loop/run_end.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace handrig::rig_loop {
namespace {

using grasp_controller::Phase;

grasp_controller::SupervisorDecision decision(Phase phase, grasp_controller::FaultCause cause = grasp_controller::FaultCause::none,
                                     int finger = -1) {
  grasp_controller::SupervisorDecision d{};
  d.phase = phase;
  d.cause = cause;
  d.fault_finger = finger;
  return d;
}

struct Fed {
  int cycles_observed{0};  ///< cycles fed until the rule ended the run (or the sequence ran out)
  grasp_controller::CycleRecord last{};
};

// Feeds cycle k at t = 0.25 k, sync k, until the rule says the run ends.
Fed feed(EndRule& rule, const std::vector<grasp_controller::SupervisorDecision>& sequence) {
  Fed fed{};
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    fed.last.time_s = 0.25 * static_cast<double>(k);
    fed.last.decision = sequence[k];
    ++fed.cycles_observed;
    if (rule.observe(fed.last.time_s, k, sequence[k])) break;
  }
  return fed;
}

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> out;
  for (const auto& [key, value] : j.items()) out.insert(key);
  return out;
}

TEST(EndRule, ReleasingReached_CompletedWithThatCycle) {
  EndRule rule{{.period_s = 0.25, .max_duration_s = 10.0, .run_on_after_fault_s = 1.0}};
  const Fed fed = feed(rule, {decision(Phase::bring_up), decision(Phase::grasping), decision(Phase::manipulating),
                              decision(Phase::holding), decision(Phase::releasing), decision(Phase::done)});
  EXPECT_EQ(fed.cycles_observed, 5);  // the releasing cycle ends it; done is never fed
  EXPECT_EQ(rule.outcome(), RunOutcome::completed);
  EXPECT_TRUE(std::isnan(rule.fault_at_s()));
  const nlohmann::json s = end_summary(rule, &fed.last, EndTruth{});
  EXPECT_EQ(s["status"], "completed");
  EXPECT_FALSE(s.contains("reason"));
  EXPECT_EQ(s["end"]["phase"], "releasing");
  EXPECT_EQ(s["end"]["time_s"], 1.0);
  EXPECT_EQ(s["end"]["sync"], 4);
  EXPECT_FALSE(s["end"].contains("fault_at_s"));
}

TEST(EndRule, HoldingWhenTheTimeRunsOut_StoppedNotCompleted) {
  // max 1.0 s: the cycles at 0, 0.25, 0.5, 0.75 run; a cycle at 1.0 would start at the limit.
  EndRule rule{{.period_s = 0.25, .max_duration_s = 1.0, .run_on_after_fault_s = 1.0}};
  const Fed fed = feed(rule, {decision(Phase::grasping), decision(Phase::manipulating), decision(Phase::holding),
                              decision(Phase::holding), decision(Phase::holding), decision(Phase::releasing)});
  EXPECT_EQ(fed.cycles_observed, 4);
  EXPECT_EQ(rule.outcome(), RunOutcome::stopped);
  const nlohmann::json s = end_summary(rule, &fed.last, EndTruth{});
  EXPECT_EQ(s["status"], "aborted");
  EXPECT_EQ(s["reason"], "run.max_duration_s reached in phase holding");
}

TEST(EndRule, FaultShownForTheRunOn_AbortedWithTheFault) {
  // Fault at t = 0.5 (sync 2); run-on 0.5 s: the cycle at 1.0 is the last.
  EndRule rule{{.period_s = 0.25, .max_duration_s = 10.0, .run_on_after_fault_s = 0.5}};
  const grasp_controller::SupervisorDecision lost = decision(Phase::fault, grasp_controller::FaultCause::device_lost, 0);
  const Fed fed = feed(rule, {decision(Phase::manipulating), decision(Phase::manipulating), lost, lost, lost, lost});
  EXPECT_EQ(fed.cycles_observed, 5);
  EXPECT_EQ(rule.outcome(), RunOutcome::faulted);
  EXPECT_EQ(rule.fault_at_s(), 0.5);
  EXPECT_EQ(rule.fault_sync(), 2U);
  EndTruth truth{.known = true, .object_position_m = kinematics::Vec3{0.0, 0.0, 0.45}, .object_z_at_fault_m = 0.44};
  const nlohmann::json s = end_summary(rule, &fed.last, truth);
  EXPECT_EQ(s["status"], "aborted");
  EXPECT_EQ(s["reason"], "the controller went to fault: device_lost, finger 0");
  EXPECT_EQ(s["controller"]["fault_finger"], 0);
  EXPECT_EQ(s["end"]["cause"], "device_lost");
  EXPECT_EQ(s["end"]["fault_at_s"], 0.5);
  EXPECT_EQ(s["end"]["fault_sync"], 2);
  EXPECT_EQ(s["end"]["object_z_at_fault_m"], 0.44);
  EXPECT_EQ(s["end"]["object_position_m"], nlohmann::json::array({0.0, 0.0, 0.45}));
}

TEST(EndRule, FaultCutShortByTheTimeLimit_StillTheFault) {
  EndRule rule{{.period_s = 0.25, .max_duration_s = 1.0, .run_on_after_fault_s = 5.0}};
  const grasp_controller::SupervisorDecision lost = decision(Phase::fault, grasp_controller::FaultCause::grasp_lost, 2);
  const Fed fed = feed(rule, {decision(Phase::manipulating), lost, lost, lost, lost});
  EXPECT_EQ(fed.cycles_observed, 4);
  EXPECT_EQ(rule.outcome(), RunOutcome::faulted);
  EXPECT_EQ(end_summary(rule, &fed.last, EndTruth{})["reason"], "the controller went to fault: grasp_lost, finger 2");
}

TEST(EndRule, StoppedFromOutsideEarly_StoppedWithTheReason) {
  EndRule rule{{.period_s = 0.25, .max_duration_s = 10.0, .run_on_after_fault_s = 1.0}};
  const Fed fed = feed(rule, {decision(Phase::bring_up), decision(Phase::grasping)});
  EXPECT_FALSE(rule.ended());
  rule.stop("stopped by a signal");
  EXPECT_EQ(rule.outcome(), RunOutcome::stopped);
  // Ended stays ended: a later cycle or stop changes nothing.
  EXPECT_TRUE(rule.observe(0.5, 2, decision(Phase::releasing)));
  rule.stop("another reason");
  EXPECT_EQ(rule.outcome(), RunOutcome::stopped);
  const nlohmann::json s = end_summary(rule, &fed.last, EndTruth{});
  EXPECT_EQ(s["status"], "aborted");
  EXPECT_EQ(s["reason"], "stopped by a signal");
  EXPECT_EQ(s["end"]["phase"], "grasping");
}

TEST(EndRule, NeverStepped_SummaryWithoutACycle) {
  EndRule rule{{.period_s = 0.25, .max_duration_s = 10.0, .run_on_after_fault_s = 1.0}};
  rule.stop("run.max_duration_s reached");
  const nlohmann::json s = end_summary(rule, nullptr, EndTruth{});
  EXPECT_EQ(s["status"], "aborted");
  EXPECT_TRUE(s["end"]["time_s"].is_null());
  EXPECT_EQ(s["end"]["phase"], "bring_up");
}

TEST(EndRule, BadConfiguration_RefusedNamingTheField) {
  auto message = [](const EndRuleConfig& c) {
    try {
      EndRule rule{c};
    } catch (const std::invalid_argument& e) {
      return std::string{e.what()};
    }
    return std::string{};
  };
  EXPECT_NE(message({.period_s = 0.0}).find("period_s"), std::string::npos);
  EXPECT_NE(message({.max_duration_s = -1.0}).find("max_duration_s"), std::string::npos);
  EXPECT_NE(message({.run_on_after_fault_s = -0.1}).find("run_on_after_fault_s"), std::string::npos);
}

TEST(EndSummary, WithAndWithoutTheTruth_SameKeys) {
  // The bus's controller knows no truth, the in-process loop does: one schema for both.
  EndRule rule{{.period_s = 0.25, .max_duration_s = 10.0, .run_on_after_fault_s = 0.0}};
  const grasp_controller::SupervisorDecision lost = decision(Phase::fault, grasp_controller::FaultCause::device_lost, 1);
  const Fed fed = feed(rule, {decision(Phase::manipulating), lost});
  const nlohmann::json with = end_summary(rule, &fed.last, EndTruth{.known = true});
  const nlohmann::json without = end_summary(rule, &fed.last, EndTruth{});
  EXPECT_EQ(keys(with), keys(without));
  EXPECT_EQ(keys(with["end"]), keys(without["end"]));
  EXPECT_EQ(keys(with["controller"]), keys(without["controller"]));
  EXPECT_EQ(keys(with["end"]), (std::set<std::string>{"phase", "cause", "fault_finger", "lost_evidence", "time_s", "sync",
                                                      "object_position_m", "fault_at_s", "fault_sync",
                                                      "object_z_at_fault_m"}));
  EXPECT_TRUE(without["end"]["object_z_at_fault_m"].is_null());
}

TEST(FaultEvent, FingerIsZeroBased_AndGraspLostNamesTheEvidence) {
  std::array<char, 104> text{};
  format_fault_event(decision(Phase::fault, grasp_controller::FaultCause::device_lost, 0), text);
  EXPECT_STREQ(text.data(), "cause device_lost, finger 0: motion stopped, the other fingers hold");
  grasp_controller::SupervisorDecision slip = decision(Phase::fault, grasp_controller::FaultCause::grasp_lost, 2);
  slip.lost_evidence.force_low = true;
  slip.lost_evidence.gap_open = true;
  format_fault_event(slip, text);
  EXPECT_STREQ(text.data(), "cause grasp_lost, finger 2, evidence force+gap: motion stopped, the other fingers hold");
  std::array<char, 8> small{};
  format_fault_event(slip, small);
  EXPECT_STREQ(small.data(), "cause g");  // truncated, terminated
  format_phase_change(Phase::holding, Phase::fault, text);
  EXPECT_STREQ(text.data(), "holding -> fault");
}

}  // namespace
}  // namespace handrig::rig_loop
