// The joint controller node: CiA 402 transitions driven by RPDO controlwords applied at the next
// SYNC, power stage, RPDO watchdog, following error window, fault reset, the SYNC counter echo.

#include <gtest/gtest.h>

#include "handrig/canopen/cia402.hpp"
#include "handrig/nodes/joint_controller_node.hpp"
#include "node_bench.hpp"
#include "scripted_hardware.hpp"

namespace handrig::nodes::testing {
namespace {

using canopen::DriveState;

constexpr std::uint8_t kNode = 0x10;

class JointNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bench.exchange(node, {NodeBench::nmt(canopen::NmtCommand::start_remote_node, kNode)});
  }
  static can::Frame command(std::uint16_t controlword, double target0 = 0.0) {
    canopen::JointCommand c{.controlword = controlword};
    c.target_position_rad[0] = target0;
    can::Frame f{};
    EXPECT_EQ(canopen::encode_joint_command(canopen::NodeId{kNode}, c, f), canopen::CodecStatus::ok);
    return f;
  }
  /// One cycle: SYNC `counter`, then the RPDO; returns the feedback's statusword.
  std::uint16_t cycle(std::uint8_t counter, std::initializer_list<can::Frame> rpdos) {
    const auto out = bench.exchange(node, {NodeBench::sync(counter)});
    bench.exchange(node, rpdos);
    const auto feedback = NodeBench::with_id(out, 0x190);
    if (feedback.size() != 1) {
      ADD_FAILURE() << "no feedback on SYNC " << int{counter};
      return 0;
    }
    canopen::JointFeedback fb{};
    EXPECT_EQ(canopen::decode_joint_feedback(feedback[0], canopen::NodeId{kNode}, fb), canopen::CodecStatus::ok);
    return fb.statusword;
  }
  void enable() {
    cycle(1, {command(0x0006)});
    cycle(2, {command(0x0007)});
    cycle(3, {command(0x000F)});
    ASSERT_EQ(cycle(4, {command(0x000F)}), 0x0237);
  }

  NodeBench bench{};
  ScriptedJoints joints{};
  JointControllerNode node{{.node = {.node = canopen::NodeId{kNode}}}, joints};
};

TEST_F(JointNodeTest, EnableSequence_StatuswordsOfCiA402AtTheFollowingSync) {
  // Switch on disabled 0x0240 -> ready 0x0231 -> switched on 0x0233 -> operation enabled 0x0237.
  EXPECT_EQ(cycle(1, {command(0x0006)}), 0x0240);
  EXPECT_EQ(cycle(2, {command(0x0007)}), 0x0231);
  EXPECT_FALSE(joints.energised);
  EXPECT_EQ(cycle(3, {command(0x000F, 0.3)}), 0x0233);
  EXPECT_TRUE(joints.energised);
  EXPECT_EQ(joints.position_commands, 0);
  EXPECT_EQ(cycle(4, {command(0x000F, 0.3)}), 0x0237);
  // Only operation enabled follows set-points: the first is the RPDO applied at SYNC 4.
  EXPECT_EQ(joints.position_commands, 1);
  EXPECT_DOUBLE_EQ(joints.commanded_position[0], 0.3);
}

TEST_F(JointNodeTest, RpdoTimeout_QuickStopAfterThreeSyncsWithoutCommand) {
  enable();  // its last RPDO (sent after SYNC 4) is applied at SYNC 5
  cycle(5, {});
  cycle(6, {});  // 1 SYNC without an RPDO
  cycle(7, {});  // 2
  EXPECT_EQ(node.drive_state(), DriveState::operation_enabled);
  EXPECT_EQ(node.cycles_without_rpdo(), 2U);
  const auto out = bench.exchange(node, {NodeBench::sync(8)});  // 3: EMCY and quick stop
  const auto emcy = NodeBench::with_id(out, 0x090);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_code, canopen::emcy_code::rpdo_timeout);
  EXPECT_EQ(node.drive_state(), DriveState::quick_stop_active);
  EXPECT_EQ(joints.quick_stops, 1);
  cycle(9, {});
  EXPECT_EQ(node.drive_state(), DriveState::switch_on_disabled);
  EXPECT_FALSE(joints.energised);
}

TEST_F(JointNodeTest, FollowingErrorBeyondWindow_FaultWithJointIndex) {
  enable();
  joints.sample.following_error_rad[4] = 0.051;  // window 0.05 rad
  const auto out = bench.exchange(node, {NodeBench::sync(5)});
  const auto emcy = NodeBench::with_id(out, 0x090);
  ASSERT_EQ(emcy.size(), 1U);
  const canopen::EmergencyMessage m = NodeBench::emcy(emcy[0]);
  EXPECT_EQ(m.error_code, canopen::emcy_code::following_error);
  EXPECT_EQ(m.manufacturer[0], 4);
  EXPECT_EQ(m.error_register, 0x21);  // device profile | generic
  EXPECT_EQ(node.drive_state(), DriveState::fault_reaction_active);
  // The same SYNC's feedback: fault reaction active 0x021F with the following error bit 0x2000.
  canopen::JointFeedback fb{};
  ASSERT_EQ(canopen::decode_joint_feedback(NodeBench::with_id(out, 0x190).at(0), canopen::NodeId{kNode}, fb),
            canopen::CodecStatus::ok);
  EXPECT_EQ(fb.statusword, 0x221F);
  EXPECT_EQ(cycle(6, {command(0x0000)}), 0x2208);  // fault
  joints.sample.following_error_rad[4] = 0.0;
  cycle(7, {command(0x0080)});
  // The rising edge is applied at SYNC 8: transition 15, EMCY 0x0000.
  const auto reset = bench.exchange(node, {NodeBench::sync(8)});
  EXPECT_EQ(node.drive_state(), DriveState::switch_on_disabled);
  const auto cleared = NodeBench::with_id(reset, 0x090);
  ASSERT_EQ(cleared.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(cleared[0]).error_code, canopen::emcy_code::error_reset);
}

TEST_F(JointNodeTest, LatestRpdoOfTheCycleWins) {
  enable();
  cycle(5, {command(0x000F, 0.1), command(0x000F, 0.2)});
  cycle(6, {command(0x000F, 0.2)});
  EXPECT_DOUBLE_EQ(joints.commanded_position[0], 0.2);
}

TEST_F(JointNodeTest, FeedbackOutsideTheLayout_NoTpdoAndInternalSoftwareFault) {
  enable();
  joints.sample.position_rad[0] = 10.5;  // beyond +-10 rad: the codec refuses it
  const auto out = bench.exchange(node, {NodeBench::sync(5)});
  EXPECT_TRUE(NodeBench::with_id(out, 0x190).empty());
  const auto emcy = NodeBench::with_id(out, 0x090);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_code, canopen::emcy_code::internal_software);
}

TEST_F(JointNodeTest, LeavingNmtOperational_StopsAFollowingDrive) {
  enable();
  bench.exchange(node, {NodeBench::nmt(canopen::NmtCommand::enter_pre_operational, kNode)});
  EXPECT_EQ(node.drive_state(), DriveState::switch_on_disabled);
  EXPECT_FALSE(joints.energised);
  EXPECT_EQ(joints.quick_stops, 1);
}

TEST_F(JointNodeTest, Feedback_EchoesTheCounterOfTheSyncItAnswersInByte3) {
  // docs/handrig.dbc JointFeedback SyncCounter 24|8: byte 3 is the counter of the SYNC handled,
  // across the wrap 240 -> 1, and 0 after a SYNC without counter (0 bytes).
  for (const std::uint8_t counter : {std::uint8_t{1}, std::uint8_t{2}, std::uint8_t{239}, std::uint8_t{240},
                                     std::uint8_t{1}, std::uint8_t{0}, std::uint8_t{2}}) {
    const auto feedback = NodeBench::with_id(bench.exchange(node, {NodeBench::sync(counter)}), 0x190);
    ASSERT_EQ(feedback.size(), 1U) << "SYNC " << int{counter};
    ASSERT_EQ(feedback[0].len, 64);
    EXPECT_EQ(feedback[0].data[3], counter);
  }
}

}  // namespace
}  // namespace handrig::nodes::testing
