// The tactile node's scan schedule: a scan read at SYNCs 1, 11, 21, ... of operation, frame i
// sent after the i-th SYNC from there, scan counter +1 per scan, the scan SYNC's counter in frame
// 4; overrun as an event EMCY.

#include <gtest/gtest.h>

#include "handrig/nodes/tactile_node.hpp"
#include "node_bench.hpp"
#include "scripted_hardware.hpp"

namespace handrig::nodes::testing {
namespace {

constexpr std::uint8_t kNode = 0x32;

class TactileNodeTest : public ::testing::Test {
 protected:
  void SetUp() override { bench.exchange(node, {NodeBench::nmt(canopen::NmtCommand::start_remote_node, kNode)}); }
  NodeBench bench{};
  ScriptedTactile array{};
  TactileNode node{{.node = {.node = canopen::NodeId{kNode}}}, array};
};

TEST_F(TactileNodeTest, Schedule_OneFramePerCycleForFiveCyclesOfTen) {
  array.image.taxels[250] = 77;
  for (std::uint8_t sync = 1; sync <= 20; ++sync) {
    const auto frames = NodeBench::with_id(bench.exchange(node, {NodeBench::sync(sync)}), 0x1B2);
    const int cycle_in_period = (sync - 1) % 10;
    if (cycle_in_period >= 5) {
      EXPECT_TRUE(frames.empty()) << "SYNC " << int{sync};
      continue;
    }
    ASSERT_EQ(frames.size(), 1U) << "SYNC " << int{sync};
    canopen::TactileFramePayload payload{};
    ASSERT_EQ(canopen::decode_tactile_frame(frames[0], canopen::NodeId{kNode}, payload), canopen::CodecStatus::ok);
    EXPECT_EQ(payload.frame_index, cycle_in_period);
    EXPECT_EQ(payload.scan_counter, sync <= 10 ? 0 : 1);
    if (payload.frame_index == 4) {
      EXPECT_EQ(payload.taxels[2], 77);  // taxel 248 + 2
    }
  }
  EXPECT_EQ(array.reads, 2);
}

TEST_F(TactileNodeTest, Overrun_StatusBitAndEventEmcy) {
  array.image.scan_overrun = true;
  const auto out = bench.exchange(node, {NodeBench::sync(1)});
  const auto emcy = NodeBench::with_id(out, 0x0B2);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_code, canopen::emcy_code::tactile_scan_overrun);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_register, 0);
  EXPECT_TRUE(node.current_scan().status.scan_overrun);
}

TEST(TactileNodeConfig, PeriodBelowFiveCycles_ThrowsAtSetUp) {
  ScriptedTactile array;
  EXPECT_THROW((TactileNode{{.node = {.node = canopen::NodeId{0x30}}, .schedule = {.period_sync_cycles = 4}}, array}),
               std::invalid_argument);
}

TEST_F(TactileNodeTest, LastFrame_CarriesTheCounterOfTheScanSync) {
  // docs/handrig.dbc Tactile SyncCounter m4 96|8: frame 4 (16 bytes) goes out after SYNC k + 4
  // and carries k, the SYNC the scan was read at; here k = 37 and, for the next scan, 47.
  for (std::uint8_t sync = 37; sync <= 51; ++sync) {
    const auto frames = NodeBench::with_id(bench.exchange(node, {NodeBench::sync(sync)}), 0x1B2);
    if (sync != 41 && sync != 51) continue;
    ASSERT_EQ(frames.size(), 1U) << "SYNC " << int{sync};
    ASSERT_EQ(frames[0].len, 16);
    EXPECT_EQ(frames[0].data[0], 4);
    EXPECT_EQ(frames[0].data[12], sync - 4);
    EXPECT_EQ(frames[0].data[13], 0);
    EXPECT_EQ(frames[0].data[15], 0);
  }
}

}  // namespace
}  // namespace handrig::nodes::testing
