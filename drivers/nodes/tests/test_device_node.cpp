// The CiA 301 face every node shares (tested on a force/torque node, the simplest profile):
// boot-up message, NMT state machine, heartbeat producer, master heartbeat supervision, SYNC
// counter gaps, and the fault / event EMCY rule.

#include <gtest/gtest.h>

#include "handrig/nodes/force_torque_node.hpp"
#include "node_bench.hpp"
#include "scripted_hardware.hpp"

namespace handrig::nodes::testing {
namespace {

using canopen::NmtCommand;
using canopen::NmtState;

constexpr std::uint8_t kNode = 0x21;

class DeviceNodeTest : public ::testing::Test {
 protected:
  NodeBench bench{};
  ScriptedForceTorque hardware{};
  ForceTorqueNode node{{.node = {.node = canopen::NodeId{kNode}}}, hardware};
};

TEST_F(DeviceNodeTest, FirstStep_SendsBootUpAndEntersPreOperational) {
  const auto out = bench.exchange(node, {});
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].id, 0x721U);
  ASSERT_EQ(out[0].len, 1);
  EXPECT_EQ(out[0].data[0], 0x00);
  EXPECT_EQ(node.nmt_state(), NmtState::pre_operational);
}

TEST_F(DeviceNodeTest, Heartbeat_EveryPeriodWithTheNmtState) {
  bench.exchange(node, {});  // boot-up at t = 10 s
  bench.now += 99ms;
  EXPECT_TRUE(bench.exchange(node, {}).empty());
  bench.now += 1ms;  // t = 10.100 s: first heartbeat, pre-operational 0x7F
  auto out = bench.exchange(node, {});
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].id, 0x721U);
  EXPECT_EQ(out[0].data[0], 0x7F);
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, kNode)});
  bench.now += 100ms;
  out = bench.exchange(node, {});
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].data[0], 0x05);
}

TEST_F(DeviceNodeTest, Nmt_FollowsCiA301AndIgnoresOtherNodes) {
  bench.exchange(node, {});
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, 0x22)});
  EXPECT_EQ(node.nmt_state(), NmtState::pre_operational);
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, canopen::kNmtAllNodes)});
  EXPECT_EQ(node.nmt_state(), NmtState::operational);
  bench.exchange(node, {NodeBench::nmt(NmtCommand::stop_remote_node, kNode)});
  EXPECT_EQ(node.nmt_state(), NmtState::stopped);
  // Stopped: no process data on SYNC.
  EXPECT_TRUE(bench.exchange(node, {NodeBench::sync(1)}).empty());
  const auto out = bench.exchange(node, {NodeBench::nmt(NmtCommand::reset_communication, kNode)});
  ASSERT_EQ(out.size(), 1U);  // boot-up again
  EXPECT_EQ(out[0].data[0], 0x00);
  EXPECT_EQ(node.nmt_state(), NmtState::pre_operational);
}

TEST_F(DeviceNodeTest, Sync_ProcessDataOnlyInOperational) {
  bench.exchange(node, {});
  EXPECT_TRUE(bench.exchange(node, {NodeBench::sync(1)}).empty());
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, kNode)});
  const auto out = bench.exchange(node, {NodeBench::sync(2)});
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].id, 0x1A1U);
}

TEST_F(DeviceNodeTest, SyncGap_EmcyEventWithMissedCountAndErrorRegisterZero) {
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, kNode)});
  bench.exchange(node, {NodeBench::sync(1)});
  // 1 -> 4: SYNCs 2 and 3 missed.
  const auto out = bench.exchange(node, {NodeBench::sync(4)});
  const auto emcy = NodeBench::with_id(out, 0x0A1);
  ASSERT_EQ(emcy.size(), 1U);
  const canopen::EmergencyMessage m = NodeBench::emcy(emcy[0]);
  EXPECT_EQ(m.error_code, canopen::emcy_code::sync_cycle_missed);
  EXPECT_EQ(m.manufacturer[1], 2);
  EXPECT_EQ(m.error_register, 0);
  EXPECT_EQ(node.counters().sync_cycles_missed, 2U);
  // The sample is still sent: the gap is reported, the cycle goes on.
  EXPECT_EQ(NodeBench::with_id(out, 0x1A1).size(), 1U);
}

TEST_F(DeviceNodeTest, SyncWithWrongLength_EmcyAndNoCycle) {
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, kNode)});
  can::Frame bad = NodeBench::sync(1);
  bad.len = 2;
  const auto out = bench.exchange(node, {bad});
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(out[0]).error_code, canopen::emcy_code::sync_length_error);
  EXPECT_EQ(node.counters().malformed_frames, 1U);
  EXPECT_EQ(node.counters().syncs_processed, 0U);
}

TEST_F(DeviceNodeTest, MasterHeartbeatLost_FaultEmcyThenClearedWhenItResumes) {
  bench.exchange(node, {NodeBench::master_heartbeat()});  // t = 10 s: supervision starts
  bench.now += 150ms;  // not more than the timeout yet
  EXPECT_TRUE(NodeBench::with_id(bench.exchange(node, {}), 0x0A1).empty());
  bench.now += 1ms;
  auto emcy = NodeBench::with_id(bench.exchange(node, {}), 0x0A1);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_code, canopen::emcy_code::heartbeat_error);
  // Communication (0x10) | generic (0x01).
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_register, 0x11);
  EXPECT_EQ(node.error_register(), 0x11);
  emcy = NodeBench::with_id(bench.exchange(node, {NodeBench::master_heartbeat()}), 0x0A1);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_code, canopen::emcy_code::error_reset);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_register, 0);
}

TEST_F(DeviceNodeTest, UnknownIdOfThisNode_CountedAndIgnored) {
  bench.exchange(node, {});
  can::Frame sdo{};
  sdo.id = 0x2A1;  // TPDO2: not in the F/T profile
  sdo.len = 8;
  EXPECT_TRUE(bench.exchange(node, {sdo}).empty());
  EXPECT_EQ(node.counters().unknown_frames, 1U);
}

TEST(DeviceNodeConfig, InvalidNodeId_ThrowsAtSetUp) {
  ScriptedForceTorque hardware;
  EXPECT_THROW((ForceTorqueNode{{.node = {.node = canopen::NodeId{0}}}, hardware}), std::invalid_argument);
  EXPECT_THROW((ForceTorqueNode{{.node = {.node = canopen::NodeId{128}}}, hardware}), std::invalid_argument);
}

}  // namespace
}  // namespace handrig::nodes::testing
