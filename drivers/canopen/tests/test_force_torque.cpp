#include "handrig/canopen/force_torque.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "golden.hpp"

namespace handrig::canopen {
namespace {

using testing::expect_frame_is_sentinel;
using testing::expect_frames_equal;
using testing::golden_frame;
using testing::sentinel_frame;

// DBC BO_ 417 (0x1A1) FtSample_F1, FD 20 bytes:
//   Fx 0|16, Fy 16|16, Fz 32|16 signed, factor 0.001 N:
//     1.5 N = 1500 = 0x05DC -> DC 05; -0.25 N = -250 = 0xFF06 -> 06 FF; 12 N = 12000 = 0x2EE0 -> E0 2E
//   Tx 48|16, Ty 64|16, Tz 80|16 signed, factor 1e-5 N*m:
//     0.01 = 1000 = 0x03E8 -> E8 03; -0.02 = -2000 = 0xF830 -> 30 F8; 0.32767 = 32767 -> FF 7F
//   SampleCounter 96|16 = 0x1234 -> 34 12
//   Saturated_Tz 117|1 = 1, TareActive 120|1 = 1, other status bits 0: bytes 14..15 = 0x0120
//   -> 20 01
//   SyncCounter 128|8 = 17 -> 11; reserved 136|24 -> 00 00 00
const can::Frame kSample = golden_frame(0x1A1, true,
                                        {0xDC, 0x05, 0x06, 0xFF, 0xE0, 0x2E, 0xE8, 0x03, 0x30, 0xF8,
                                         0xFF, 0x7F, 0x34, 0x12, 0x20, 0x01, 0x11, 0x00, 0x00, 0x00});

ForceTorqueSample golden_sample() {
  ForceTorqueSample sample{};
  sample.force_n = {1.5, -0.25, 12.0};
  sample.torque_n_m = {0.01, -0.02, 0.32767};
  sample.sample_counter = 0x1234;
  sample.status.saturated[5] = true;
  sample.status.tare_active = true;
  sample.sync_counter = 17;
  return sample;
}

// DBC BO_ 544 (0x220) FtCommand_F0, classic 1 byte: Command 0|8 = 1 (tare).
const can::Frame kTare = golden_frame(0x220, false, {0x01});

TEST(CanopenForceTorque, EncodeSample_MatchesGolden) {
  can::Frame frame{};
  ASSERT_EQ(encode_force_torque_sample(NodeId{0x21}, golden_sample(), frame), CodecStatus::ok);
  expect_frames_equal(frame, kSample);
}

TEST(CanopenForceTorque, DecodeSample_Golden_GivesValuesExactly) {
  ForceTorqueSample sample{};
  ASSERT_EQ(decode_force_torque_sample(kSample, NodeId{0x21}, sample), CodecStatus::ok);
  const ForceTorqueSample expected = golden_sample();
  EXPECT_EQ(sample.force_n, expected.force_n);
  EXPECT_EQ(sample.torque_n_m, expected.torque_n_m);
  EXPECT_EQ(sample.sample_counter, 0x1234);
  EXPECT_EQ(sample.status, expected.status);
  EXPECT_EQ(sample.sync_counter, 17);
}

TEST(CanopenForceTorque, DecodeSample_ReservedBytesIgnored) {
  auto frame = kSample;
  frame.data[17] = 0xFF;
  frame.data[19] = 0xA5;
  ForceTorqueSample sample{};
  ASSERT_EQ(decode_force_torque_sample(frame, NodeId{0x21}, sample), CodecStatus::ok);
  EXPECT_EQ(sample.sync_counter, 17);
}

TEST(CanopenForceTorque, SyncCounter_BeyondCiA301Range_RefusedBothWays) {
  ForceTorqueSample sample = golden_sample();
  sample.sync_counter = 241;
  can::Frame frame = sentinel_frame();
  EXPECT_EQ(encode_force_torque_sample(NodeId{0x21}, sample, frame), CodecStatus::value_out_of_range);
  expect_frame_is_sentinel(frame);
  sample.sync_counter = 240;
  ASSERT_EQ(encode_force_torque_sample(NodeId{0x21}, sample, frame), CodecStatus::ok);
  EXPECT_EQ(frame.data[16], 0xF0);
  auto beyond = kSample;
  beyond.data[16] = 0xF1;
  ForceTorqueSample decoded{};
  EXPECT_EQ(decode_force_torque_sample(beyond, NodeId{0x21}, decoded), CodecStatus::value_out_of_range);
}

TEST(CanopenForceTorque, StatusBits_EachAxisAndFault) {
  ForceTorqueSample sample{};
  sample.status.saturated = {true, false, true, false, false, false};
  sample.status.sensor_fault = true;
  can::Frame frame{};
  ASSERT_EQ(encode_force_torque_sample(NodeId{0x20}, sample, frame), CodecStatus::ok);
  EXPECT_EQ(frame.data[14], 0x05);  // bits 0 and 2
  EXPECT_EQ(frame.data[15], 0x80);  // bit 15
  ForceTorqueSample decoded{};
  ASSERT_EQ(decode_force_torque_sample(frame, NodeId{0x20}, decoded), CodecStatus::ok);
  EXPECT_EQ(decoded.status, sample.status);
}

TEST(CanopenForceTorque, EncodeSample_OutOfRange_RefusedFrameUntouched) {
  can::Frame frame = sentinel_frame();
  ForceTorqueSample sample = golden_sample();
  sample.force_n[1] = 32.768;
  EXPECT_EQ(encode_force_torque_sample(NodeId{0x21}, sample, frame), CodecStatus::value_out_of_range);
  sample = golden_sample();
  sample.torque_n_m[0] = -0.32768;
  EXPECT_EQ(encode_force_torque_sample(NodeId{0x21}, sample, frame), CodecStatus::value_out_of_range);
  sample = golden_sample();
  sample.torque_n_m[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(encode_force_torque_sample(NodeId{0x21}, sample, frame), CodecStatus::value_out_of_range);
  EXPECT_EQ(encode_force_torque_sample(NodeId{0}, golden_sample(), frame), CodecStatus::bad_node_id);
  expect_frame_is_sentinel(frame);
}

TEST(CanopenForceTorque, DecodeSample_BadFrames_RefusedOutputUntouched) {
  ForceTorqueSample sample{};
  sample.sample_counter = 77;
  EXPECT_EQ(decode_force_torque_sample(kSample, NodeId{0x22}, sample), CodecStatus::wrong_id);
  EXPECT_EQ(decode_force_torque_sample(kSample, NodeId{0x80}, sample), CodecStatus::bad_node_id);
  auto classic = kSample;
  classic.fd = false;
  EXPECT_EQ(decode_force_torque_sample(classic, NodeId{0x21}, sample), CodecStatus::wrong_format);
  auto long_frame = kSample;
  long_frame.len = 24;
  EXPECT_EQ(decode_force_torque_sample(long_frame, NodeId{0x21}, sample), CodecStatus::wrong_length);
  auto old_layout = kSample;
  old_layout.len = 16;  // the layout before the SYNC counter echo
  EXPECT_EQ(decode_force_torque_sample(old_layout, NodeId{0x21}, sample), CodecStatus::wrong_length);
  auto reserved_count = kSample;
  reserved_count.data[8] = 0x00;
  reserved_count.data[9] = 0x80;  // Ty = -32768: reserved
  EXPECT_EQ(decode_force_torque_sample(reserved_count, NodeId{0x21}, sample),
            CodecStatus::value_out_of_range);
  auto reserved_fx = kSample;
  reserved_fx.data[0] = 0x00;
  reserved_fx.data[1] = 0x80;  // Fx = -32768
  EXPECT_EQ(decode_force_torque_sample(reserved_fx, NodeId{0x21}, sample),
            CodecStatus::value_out_of_range);
  EXPECT_EQ(sample.sample_counter, 77);
}

TEST(CanopenForceTorque, TareCommand_BothWays) {
  can::Frame frame{};
  ASSERT_EQ(encode_force_torque_command(NodeId{0x20}, ForceTorqueCommand::tare, frame),
            CodecStatus::ok);
  expect_frames_equal(frame, kTare);
  ForceTorqueCommand command{ForceTorqueCommand::clear_tare};
  ASSERT_EQ(decode_force_torque_command(kTare, NodeId{0x20}, command), CodecStatus::ok);
  EXPECT_EQ(command, ForceTorqueCommand::tare);
  ASSERT_EQ(decode_force_torque_command(golden_frame(0x220, false, {0x02}), NodeId{0x20}, command),
            CodecStatus::ok);
  EXPECT_EQ(command, ForceTorqueCommand::clear_tare);
}

TEST(CanopenForceTorque, TareCommand_BadInput_Refused) {
  ForceTorqueCommand command{ForceTorqueCommand::clear_tare};
  const NodeId node{0x20};
  EXPECT_EQ(decode_force_torque_command(kTare, NodeId{0x21}, command), CodecStatus::wrong_id);
  EXPECT_EQ(decode_force_torque_command(golden_frame(0x220, true, {0x01}), node, command),
            CodecStatus::wrong_format);
  EXPECT_EQ(decode_force_torque_command(golden_frame(0x220, false, {0x01, 0x00}), node, command),
            CodecStatus::wrong_length);
  EXPECT_EQ(decode_force_torque_command(golden_frame(0x220, false, {0x03}), node, command),
            CodecStatus::value_out_of_range);
  EXPECT_EQ(decode_force_torque_command(kTare, NodeId{0}, command), CodecStatus::bad_node_id);
  EXPECT_EQ(command, ForceTorqueCommand::clear_tare);
  can::Frame frame = sentinel_frame();
  EXPECT_EQ(encode_force_torque_command(node, static_cast<ForceTorqueCommand>(0), frame),
            CodecStatus::value_out_of_range);
  EXPECT_EQ(encode_force_torque_command(NodeId{0}, ForceTorqueCommand::tare, frame),
            CodecStatus::bad_node_id);
  expect_frame_is_sentinel(frame);
}

}  // namespace
}  // namespace handrig::canopen
