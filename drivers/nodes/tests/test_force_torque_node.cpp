// The force/torque node: sample scaling and counter, saturation clamping, tare and its refusal
// while saturated, sensor fault, the SYNC counter echo.

#include <gtest/gtest.h>

#include "handrig/nodes/force_torque_node.hpp"
#include "node_bench.hpp"
#include "scripted_hardware.hpp"

namespace handrig::nodes::testing {
namespace {

constexpr std::uint8_t kNode = 0x20;

class ForceTorqueNodeTest : public ::testing::Test {
 protected:
  void SetUp() override { bench.exchange(node, {NodeBench::nmt(canopen::NmtCommand::start_remote_node, kNode)}); }
  canopen::ForceTorqueSample sample_at(std::uint8_t counter, std::vector<can::Frame>* all = nullptr) {
    const auto out = bench.exchange(node, {NodeBench::sync(counter)});
    if (all != nullptr) *all = out;
    canopen::ForceTorqueSample s{};
    const auto frames = NodeBench::with_id(out, 0x1A0);
    if (frames.size() != 1) {
      ADD_FAILURE() << "no sample";
      return s;
    }
    EXPECT_EQ(canopen::decode_force_torque_sample(frames[0], canopen::NodeId{kNode}, s), canopen::CodecStatus::ok);
    return s;
  }
  static can::Frame tare(canopen::ForceTorqueCommand c) {
    can::Frame f{};
    EXPECT_EQ(canopen::encode_force_torque_command(canopen::NodeId{kNode}, c, f), canopen::CodecStatus::ok);
    return f;
  }
  NodeBench bench{};
  ScriptedForceTorque sensor{};
  ForceTorqueNode node{{.node = {.node = canopen::NodeId{kNode}}}, sensor};
};

TEST_F(ForceTorqueNodeTest, Sample_ScaledAndCounted) {
  sensor.reading.force_n = {1.0, -0.001, 32.767};
  sensor.reading.torque_n_m = {0.00001, 0.0, -0.32767};
  const auto first = sample_at(1);
  EXPECT_EQ(first.sample_counter, 0);
  EXPECT_DOUBLE_EQ(first.force_n[1], -0.001);
  EXPECT_DOUBLE_EQ(first.force_n[2], 32.767);
  EXPECT_DOUBLE_EQ(first.torque_n_m[0], 0.00001);
  EXPECT_DOUBLE_EQ(first.torque_n_m[2], -0.32767);
  EXPECT_FALSE(first.status.saturated[2]);  // at the limit, not beyond
  EXPECT_EQ(sample_at(2).sample_counter, 1);
}

TEST_F(ForceTorqueNodeTest, BeyondRangeOrSaturated_ClampedToTheLimitWithItsBit) {
  sensor.reading.force_n = {-40.0, 0.0, 0.0};
  sensor.reading.torque_n_m = {0.0, 0.1, 0.0};
  sensor.reading.saturated[4] = true;
  const auto s = sample_at(1);
  EXPECT_DOUBLE_EQ(s.force_n[0], -32.767);
  EXPECT_TRUE(s.status.saturated[0]);
  EXPECT_DOUBLE_EQ(s.torque_n_m[1], 0.32767);
  EXPECT_TRUE(s.status.saturated[4]);
  EXPECT_FALSE(s.status.saturated[1]);
}

TEST_F(ForceTorqueNodeTest, Tare_OffsetFromTheNextSyncSample) {
  sensor.reading.force_n = {0.2, 0.0, 1.5};
  sample_at(1);
  bench.exchange(node, {tare(canopen::ForceTorqueCommand::tare)});
  const auto tared = sample_at(2);
  EXPECT_TRUE(tared.status.tare_active);
  EXPECT_DOUBLE_EQ(tared.force_n[2], 0.0);
  sensor.reading.force_n = {0.2, 0.0, 1.0};
  EXPECT_DOUBLE_EQ(sample_at(3).force_n[2], -0.5);
  bench.exchange(node, {tare(canopen::ForceTorqueCommand::clear_tare)});
  const auto cleared = sample_at(4);
  EXPECT_FALSE(cleared.status.tare_active);
  EXPECT_DOUBLE_EQ(cleared.force_n[2], 1.0);
}

TEST_F(ForceTorqueNodeTest, TareWhileSaturated_RefusedWithEmcyOffsetUnchanged) {
  sensor.reading.force_n = {0.0, 5.0, 0.0};
  sensor.reading.saturated[1] = true;
  bench.exchange(node, {tare(canopen::ForceTorqueCommand::tare)});
  std::vector<can::Frame> out;
  const auto s = sample_at(1, &out);
  EXPECT_FALSE(s.status.tare_active);
  const auto emcy = NodeBench::with_id(out, 0x0A0);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_code, canopen::emcy_code::force_torque_tare_failed);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).manufacturer[0], 1);  // Fy
  EXPECT_EQ(node.tare_offset()[1], 0.0);
}

TEST_F(ForceTorqueNodeTest, GaugeFault_SensorFaultBitAndFaultEmcyUntilGone) {
  sensor.fault = {.emcy_code = canopen::emcy_code::force_torque_gauge_fault,
                  .error_register = canopen::error_register::manufacturer,
                  .manufacturer = {2, 0, 0, 0, 0}};
  std::vector<can::Frame> out;
  EXPECT_TRUE(sample_at(1, &out).status.sensor_fault);
  auto emcy = NodeBench::with_id(out, 0x0A0);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_register, 0x81);
  sample_at(2, &out);
  EXPECT_TRUE(NodeBench::with_id(out, 0x0A0).empty());  // once, not every cycle
  sensor.fault = {};
  EXPECT_FALSE(sample_at(3, &out).status.sensor_fault);
  emcy = NodeBench::with_id(out, 0x0A0);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(emcy[0]).error_code, canopen::emcy_code::error_reset);
}

TEST_F(ForceTorqueNodeTest, TareCommandWithWrongLength_PdoLengthErrorEvent) {
  can::Frame bad = tare(canopen::ForceTorqueCommand::tare);
  bad.len = 2;
  const auto out = bench.exchange(node, {bad});
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(NodeBench::emcy(out[0]).error_code, canopen::emcy_code::pdo_length_error);
  EXPECT_EQ(node.counters().malformed_frames, 1U);
}

TEST_F(ForceTorqueNodeTest, Sample_EchoesTheCounterOfItsSyncInByte16) {
  // docs/handrig.dbc FtSample SyncCounter 128|8 in a 20-byte frame, reserved bytes 17..19 zero.
  for (const std::uint8_t counter : {std::uint8_t{5}, std::uint8_t{6}, std::uint8_t{0}, std::uint8_t{240}}) {
    std::vector<can::Frame> out;
    (void)sample_at(counter, &out);
    const auto frames = NodeBench::with_id(out, 0x1A0);
    ASSERT_EQ(frames.size(), 1U);
    ASSERT_EQ(frames[0].len, 20);
    EXPECT_EQ(frames[0].data[16], counter);
    EXPECT_EQ(frames[0].data[17], 0);
    EXPECT_EQ(frames[0].data[18], 0);
    EXPECT_EQ(frames[0].data[19], 0);
  }
}

}  // namespace
}  // namespace handrig::nodes::testing
