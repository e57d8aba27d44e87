// The rig's one control loop (ControlLoop) against a scripted hand: the order of read, step and
// write in a cycle, what happens while the hand is not ready, the hand's failure, the cycle and
// time limits, and the key (HandRead::sync) each signals row carries. Expected values are the
// script's, counted by hand.
#include "handrig/rig_loop/control_loop.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <cstdint>
#include <string>
#include <vector>

namespace handrig::rig_loop {
namespace {

using namespace std::chrono_literals;

/// A hand whose readings are ready from read number `ready_from` (1-based) on, that fails at
/// read `fail_at` (0: never), and whose plant has stepped 10 x reads times (an arbitrary key, so
/// that the loop is seen to carry the hand's key, not its own count).
class ScriptedHand final : public grasp_controller::HandInterface {
 public:
  ScriptedHand(std::uint64_t ready_from, std::uint64_t fail_at) : ready_from_{ready_from}, fail_at_{fail_at} {}
  void start(std::chrono::microseconds now) noexcept override { log.push_back("start " + std::to_string(now.count())); }
  grasp_controller::HandRead read(std::chrono::microseconds now, grasp_controller::ControllerInputs& inputs) noexcept override {
    ++reads;
    log.push_back("read");
    grasp_controller::HandRead out{};
    if (fail_at_ != 0 && reads == fail_at_) {
      out.failure = "scripted failure";
      return out;
    }
    inputs.time_s = static_cast<double>(now.count()) * 1e-6;
    out.ready = reads >= ready_from_;
    out.complete = reads % 2 == 0;
    out.sync = 10 * reads;
    return out;
  }
  void write(std::chrono::microseconds /*now*/, const grasp_controller::CycleRecord* record) noexcept override {
    log.push_back(record != nullptr ? "write record" : "write none");
  }
  void stop() noexcept override { log.push_back("stop"); }

  std::vector<std::string> log;
  std::uint64_t reads{0};

 private:
  std::uint64_t ready_from_;
  std::uint64_t fail_at_;
};

ControlLoopConfig loop_config(double max_duration_s, std::uint64_t max_cycles = 0) {
  return ControlLoopConfig{.end = {.period_s = 0.001, .max_duration_s = max_duration_s, .run_on_after_fault_s = 1.0},
                           .deadline_us = 0.0,
                           .planned_cycles = 100,
                           .max_cycles = max_cycles};
}

std::chrono::microseconds at_cycle(int k) { return std::chrono::microseconds{1000 * k}; }

TEST(ControlLoop, UntilTheHandIsReady_TheControllerDoesNotStepAndWriteGetsNoRecord) {
  ScriptedHand hand{3, 0};
  grasp_controller::GraspController controller{grasp_controller::GraspControllerConfig{}};
  ControlLoop loop{loop_config(1.0), hand, controller};
  loop.start(at_cycle(0));
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(loop.cycle(at_cycle(k)));
  const std::vector<std::string> expected{"start 0",    "read", "write none",   "read", "write none",
                                          "read",       "write record", "read", "write record"};
  EXPECT_EQ(hand.log, expected);
  EXPECT_TRUE(loop.stepped());
  ASSERT_NE(loop.last_record(), nullptr);
  EXPECT_DOUBLE_EQ(loop.record().time_s, 0.003);  // the inputs' time of the 4th read
  EXPECT_EQ(loop.summary().cycles(), 2U);         // rows for the stepped cycles only
  EXPECT_EQ(loop.cycles(), 4U);
  EXPECT_EQ(loop.last_read().sync, 40U);
  EXPECT_EQ(loop.end_rule().last_sync(), 40U);  // the end rule sees the hand's key
}

TEST(ControlLoop, TheHandFails_TheRunStopsWithItsReasonAndNoNewRecord) {
  ScriptedHand hand{1, 3};
  grasp_controller::GraspController controller{grasp_controller::GraspControllerConfig{}};
  ControlLoop loop{loop_config(1.0), hand, controller};
  loop.start(at_cycle(0));
  EXPECT_TRUE(loop.cycle(at_cycle(0)));
  EXPECT_TRUE(loop.cycle(at_cycle(1)));
  EXPECT_FALSE(loop.cycle(at_cycle(2)));
  EXPECT_EQ(hand.log.back(), "read");  // no write after the failed read
  EXPECT_FALSE(loop.stepped());
  EXPECT_EQ(loop.end_rule().outcome(), RunOutcome::stopped);
  EXPECT_STREQ(loop.end_rule().stop_reason(), "scripted failure");
  EXPECT_EQ(loop.summary().cycles(), 2U);
  EXPECT_FALSE(loop.cycle(at_cycle(3)));  // ended: no more reads
  EXPECT_EQ(hand.reads, 3U);
}

TEST(ControlLoop, CycleLimit_StopsAfterThatManyCycles) {
  ScriptedHand hand{1, 0};
  grasp_controller::GraspController controller{grasp_controller::GraspControllerConfig{}};
  ControlLoop loop{loop_config(1.0, 5), hand, controller};
  loop.start(at_cycle(0));
  int cycles = 0;
  while (loop.cycle(at_cycle(cycles))) ++cycles;
  EXPECT_EQ(cycles + 1, 5);
  EXPECT_EQ(hand.reads, 5U);
  EXPECT_EQ(loop.end_rule().outcome(), RunOutcome::stopped);
  EXPECT_STREQ(loop.end_rule().stop_reason(), "the cycle limit (--cycles) reached");
}

TEST(ControlLoop, HandNeverReady_TheTimeLimitStillEndsTheRun) {
  ScriptedHand hand{1000, 0};
  grasp_controller::GraspController controller{grasp_controller::GraspControllerConfig{}};
  ControlLoop loop{loop_config(0.010), hand, controller};
  loop.start(at_cycle(0));
  int k = 0;
  while (loop.cycle(at_cycle(k))) ++k;
  // Read k + 1 is at k ms: the run ends in the cycle at 10 ms, the 11th.
  EXPECT_EQ(hand.reads, 11U);
  EXPECT_EQ(loop.last_record(), nullptr);
  EXPECT_STREQ(loop.end_rule().stop_reason(), "run.max_duration_s reached");
}

TEST(ControlLoop, APlantRecorderWithoutATruthSource_IsRefused) {
  ScriptedHand hand{1, 0};
  grasp_controller::GraspController controller{grasp_controller::GraspControllerConfig{}};
  ControlLoop loop{loop_config(1.0), hand, controller};
  const std::filesystem::path path{std::filesystem::path{::testing::TempDir()} / "control_loop_test_plant.csv"};
  std::filesystem::remove(path);  // left by an earlier run
  rig_record::RunRecorder plant_csv{path, {}, rig_record::plant_truth_schema()};
  EXPECT_THROW(loop.set_record(LoopRecord{.truth = &plant_csv}), std::logic_error);
  (void)plant_csv.finish();
  loop.start(at_cycle(0));
  (void)loop.cycle(at_cycle(0));
  EXPECT_THROW(loop.set_record(LoopRecord{}), std::logic_error);  // the loop has run
}

}  // namespace
}  // namespace handrig::rig_loop
