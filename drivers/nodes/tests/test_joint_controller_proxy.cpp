// The joint controller proxy's use of the SYNC counter echo (JointFeedback byte 3), fed frames
// built byte by byte from docs/handrig.dbc (JointFeedback_J0, 0x190, 64 bytes), not by the
// encoder: a reading is fresh only if its echo is the current SYNC's counter, a late frame is
// counted and never fresh, and the on-time frame of a cycle wins whatever the order.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>

#include "dbc_frames.hpp"
#include "handrig/nodes/joint_controller_proxy.hpp"

namespace handrig::nodes::testing {
namespace {

using namespace std::chrono_literals;

can::Frame feedback(std::uint8_t sync_counter, std::int32_t q0_urad) { return joint_feedback(sync_counter, q0_urad); }

class JointProxySync : public ::testing::Test {
 protected:
  /// Starts the cycle of the SYNC with `counter`.
  void sync(std::uint8_t counter) {
    now += 1ms;
    proxy.begin_cycle(counter, now);
  }
  void receive(const can::Frame& frame) { ASSERT_TRUE(proxy.handle(frame, now)); }
  [[nodiscard]] const JointReading& reading() const { return proxy.reading(); }
  [[nodiscard]] const ProxyCounters& counters() const { return proxy.counters(); }

  JointControllerProxy proxy{{.node = canopen::NodeId{0x10}}};
  std::chrono::microseconds now{5s};
};

TEST_F(JointProxySync, EchoOfTheCurrentSync_Fresh) {
  sync(7);
  receive(feedback(7, 7000));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 7);
  EXPECT_EQ(reading().stamp.received_at, now);
  EXPECT_DOUBLE_EQ(reading().feedback.position_rad[0], 0.007);
  EXPECT_EQ(reading().feedback.sync_counter, 7);
  EXPECT_EQ(counters().frames_accepted, 1U);
  EXPECT_EQ(counters().late_frames, 0U);
  EXPECT_EQ(proxy.state(), DeviceState::operational);
}

TEST_F(JointProxySync, LateFrameAlone_KeptWithItsOwnStampNotFresh) {
  sync(7);
  receive(feedback(7, 7000));
  sync(8);  // its feedback is late...
  sync(9);  // ...and arrives here, alone
  receive(feedback(8, 8000));
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 8);
  EXPECT_DOUBLE_EQ(reading().feedback.position_rad[0], 0.008);  // newer than SYNC 7's: kept
  EXPECT_EQ(proxy.sync_age_cycles(reading().stamp.sync_counter), 1U);
  EXPECT_EQ(counters().late_frames, 1U);
  EXPECT_EQ(counters().frames_accepted, 1U);
  EXPECT_EQ(counters().ambiguous_cycles, 0U);
  sync(10);
  // Cycles 8 and 9 ended without an answer to their SYNC.
  EXPECT_EQ(counters().cycles_without_data, 2U);
}

TEST_F(JointProxySync, LateThenOnTime_SameCycle_OnTimeUsed) {
  sync(4);
  receive(feedback(4, 4000));
  sync(5);  // no feedback in this cycle
  sync(6);
  receive(feedback(5, 5000));
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 5);
  receive(feedback(6, 6000));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 6);
  EXPECT_DOUBLE_EQ(reading().feedback.position_rad[0], 0.006);
  EXPECT_EQ(counters().late_frames, 1U);
  EXPECT_EQ(counters().ambiguous_cycles, 0U);
  EXPECT_EQ(counters().duplicate_frames, 0U);
}

TEST_F(JointProxySync, OnTimeThenLate_SameCycle_OnTimeKept) {
  sync(5);
  sync(6);
  receive(feedback(6, 6000));
  receive(feedback(5, 5000));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 6);
  EXPECT_DOUBLE_EQ(reading().feedback.position_rad[0], 0.006);
  EXPECT_EQ(counters().late_frames, 1U);
  EXPECT_EQ(counters().ambiguous_cycles, 0U);
}

TEST_F(JointProxySync, LateFrameOlderThanTheReading_ValuesNotTaken) {
  sync(5);
  receive(feedback(5, 5000));
  sync(6);
  receive(feedback(6, 6000));
  sync(7);
  receive(feedback(5, 5000));  // a copy of SYNC 5's, delayed two cycles
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 6);
  EXPECT_DOUBLE_EQ(reading().feedback.position_rad[0], 0.006);
  EXPECT_EQ(counters().late_frames, 1U);
}

TEST_F(JointProxySync, EchoAcrossTheCounterWrap_Late) {
  sync(239);
  receive(feedback(239, 1));
  sync(240);
  sync(1);
  receive(feedback(240, 2));
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 240);
  EXPECT_EQ(proxy.sync_age_cycles(240), 1U);
  receive(feedback(1, 3));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 1);
  EXPECT_EQ(counters().late_frames, 1U);
}

TEST_F(JointProxySync, EchoOfNoRecentSync_LateAndNotTaken) {
  sync(7);
  receive(feedback(7, 7000));
  sync(8);
  receive(feedback(0, 1111));  // answers a SYNC without counter, but this one had one
  receive(feedback(100, 2222));  // none of the remembered SYNCs had 100
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 7);
  EXPECT_DOUBLE_EQ(reading().feedback.position_rad[0], 0.007);
  EXPECT_EQ(counters().late_frames, 2U);
}

TEST_F(JointProxySync, TwoDifferentFramesBothEchoingTheCurrentSync_Ambiguous) {
  // With counters in use only a faulty sender or corruption does this; which one is right is
  // unknowable, so the cycle is not fresh. The same frame twice is a duplicate.
  sync(9);
  receive(feedback(9, 9000));
  receive(feedback(9, 9000));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(counters().duplicate_frames, 1U);
  receive(feedback(9, 9001));
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_DOUBLE_EQ(reading().feedback.position_rad[0], 0.009);  // the first stays
  EXPECT_EQ(counters().ambiguous_cycles, 1U);
  EXPECT_EQ(counters().late_frames, 0U);
}

TEST_F(JointProxySync, SyncWithoutCounter_SecondDifferentFrameAmbiguous) {
  // Every echo is 0: a late frame beside the new one cannot be told apart, as before the echo.
  sync(0);
  receive(feedback(0, 1000));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 0);
  receive(feedback(0, 2000));
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(counters().ambiguous_cycles, 1U);
  EXPECT_EQ(counters().late_frames, 0U);
  sync(0);
  receive(feedback(0, 3000));
  EXPECT_TRUE(reading().stamp.fresh);
}

TEST_F(JointProxySync, SyncAges_OverTheRememberedHistory) {
  EXPECT_FALSE(proxy.sync_age_cycles(1).has_value());  // no SYNC yet
  for (std::uint8_t counter = 1; counter <= 40; ++counter) sync(counter);
  EXPECT_EQ(proxy.sync_age_cycles(40), 0U);
  EXPECT_EQ(proxy.sync_age_cycles(9), 31U);
  EXPECT_FALSE(proxy.sync_age_cycles(8).has_value());  // beyond the 32 remembered
  EXPECT_FALSE(proxy.sync_age_cycles(0).has_value());
}

}  // namespace
}  // namespace handrig::nodes::testing
