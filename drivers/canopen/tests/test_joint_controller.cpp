#include "handrig/canopen/joint_controller.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "golden.hpp"

namespace handrig::canopen {
namespace {

using testing::expect_frame_is_sentinel;
using testing::expect_frames_equal;
using testing::golden_frame;
using testing::sentinel_frame;

// DBC BO_ 528 (0x210) JointCommand_J0, FD 32 bytes, CSP (mode 8):
//   Controlword 0|16 = 0x000F (enable operation)               -> 0F 00
//   ModeOfOperation 16|8 = 8                                    -> 08, reserved 24|8 -> 00
//   Target_q0..5 32+32i|32 signed, factor 1e-6 rad:
//     -10 rad       = -10000000 = 0xFF676980                     -> 80 69 67 FF
//     +10 rad       = +10000000 = 0x00989680                     -> 80 96 98 00
//     0.123456 rad  =    123456 = 0x0001E240                     -> 40 E2 01 00
//     -1e-6 rad     =        -1 = 0xFFFFFFFF                     -> FF FF FF FF
//     7e-6 rad      =         7                                  -> 07 00 00 00
//     0 rad                                                      -> 00 00 00 00
//   reserved 224|32                                              -> 00 00 00 00
const can::Frame kCommandCsp = golden_frame(
    0x210, true,
    {0x0F, 0x00, 0x08, 0x00, 0x80, 0x69, 0x67, 0xFF, 0x80, 0x96, 0x98, 0x00, 0x40, 0xE2, 0x01, 0x00,
     0xFF, 0xFF, 0xFF, 0xFF, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00});
const std::array<double, 6> kCspTargets{-10.0, 10.0, 0.123456, -0.000001, 0.000007, 0.0};

// DBC BO_ 530 (0x212) JointCommand_J2, CSV (mode 9), controlword 0x000F, factor 1e-6 rad/s:
//   -20 rad/s = -20000000 = 0xFECED300 -> 00 D3 CE FE;  +20 rad/s = 0x01312D00 -> 00 2D 31 01
//   0.5 rad/s = 500000 = 0x0007A120 -> 20 A1 07 00;    -0.5 rad/s = 0xFFF85EE0 -> E0 5E F8 FF
//   1e-6 rad/s = 1 -> 01 00 00 00;                     -1e-6 rad/s = -1 -> FF FF FF FF
const can::Frame kCommandCsv = golden_frame(
    0x212, true,
    {0x0F, 0x00, 0x09, 0x00, 0x00, 0xD3, 0xCE, 0xFE, 0x00, 0x2D, 0x31, 0x01, 0x20, 0xA1, 0x07, 0x00,
     0xE0, 0x5E, 0xF8, 0xFF, 0x01, 0x00, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x00});
const std::array<double, 6> kCsvTargets{-20.0, 20.0, 0.5, -0.5, 0.000001, -0.000001};

// DBC BO_ 401 (0x191) JointFeedback_J1, FD 64 bytes:
//   Statusword 0|16 = 0x0237 (operation enabled + voltage + remote) -> 37 02
//   ModeDisplay 16|8 = 8 -> 08
//   SyncCounter 24|8 = 240, the highest CiA 301 counter -> F0
//   Position_q0..5 32+32i|32, factor 1e-6 rad: 0.5, -0.25, 1.0, 0, -1.5, 2.0 rad
//     500000 = 0x0007A120 -> 20 A1 07 00;  -250000 = 0xFFFC2F70 -> 70 2F FC FF
//     1000000 = 0x000F4240 -> 40 42 0F 00; 0 -> 00 00 00 00
//     -1500000 = 0xFFE91CA0 -> A0 1C E9 FF; 2000000 = 0x001E8480 -> 80 84 1E 00
//   Velocity_q0..5 224+32i|32, factor 1e-6 rad/s: 0.1, -0.2, 0, 3.0, -0.001, 20 rad/s
//     100000 = 0x000186A0 -> A0 86 01 00;  -200000 = 0xFFFCF2C0 -> C0 F2 FC FF
//     0 -> 00 00 00 00;                    3000000 = 0x002DC6C0 -> C0 C6 2D 00
//     -1000 = 0xFFFFFC18 -> 18 FC FF FF;   20000000 = 0x01312D00 -> 00 2D 31 01
//   FollowingError_q0..5 416+16i|16, factor 1e-5 rad: 1e-5, -2e-5, 0, 0.32767, -0.32767, 0.001
//     1 -> 01 00; -2 -> FE FF; 0 -> 00 00; 32767 -> FF 7F; -32767 = 0x8001 -> 01 80; 100 -> 64 00
const can::Frame kFeedback = golden_frame(
    0x191, true,
    {0x37, 0x02, 0x08, 0xF0,                                                  // header
     0x20, 0xA1, 0x07, 0x00, 0x70, 0x2F, 0xFC, 0xFF, 0x40, 0x42, 0x0F, 0x00,  // q0..q2
     0x00, 0x00, 0x00, 0x00, 0xA0, 0x1C, 0xE9, 0xFF, 0x80, 0x84, 0x1E, 0x00,  // q3..q5
     0xA0, 0x86, 0x01, 0x00, 0xC0, 0xF2, 0xFC, 0xFF, 0x00, 0x00, 0x00, 0x00,  // qd0..qd2
     0xC0, 0xC6, 0x2D, 0x00, 0x18, 0xFC, 0xFF, 0xFF, 0x00, 0x2D, 0x31, 0x01,  // qd3..qd5
     0x01, 0x00, 0xFE, 0xFF, 0x00, 0x00, 0xFF, 0x7F, 0x01, 0x80, 0x64, 0x00}); // e0..e5

JointFeedback golden_feedback() {
  JointFeedback feedback{};
  feedback.statusword = 0x0237;
  feedback.mode_display = OperationMode::cyclic_synchronous_position;
  feedback.sync_counter = 240;
  feedback.position_rad = {0.5, -0.25, 1.0, 0.0, -1.5, 2.0};
  feedback.velocity_rad_per_s = {0.1, -0.2, 0.0, 3.0, -0.001, 20.0};
  feedback.following_error_rad = {0.00001, -0.00002, 0.0, 0.32767, -0.32767, 0.001};
  return feedback;
}

TEST(CanopenJointCommand, EncodeCsp_MatchesGolden) {
  JointCommand command{};
  command.controlword = 0x000F;
  command.mode = OperationMode::cyclic_synchronous_position;
  command.target_position_rad = kCspTargets;
  command.target_velocity_rad_per_s = {99.0, 99.0, 99.0, 99.0, 99.0, 99.0};  // not sent in CSP
  can::Frame frame{};
  ASSERT_EQ(encode_joint_command(NodeId{0x10}, command, frame), CodecStatus::ok);
  expect_frames_equal(frame, kCommandCsp);
}

TEST(CanopenJointCommand, DecodeCsp_Golden_GivesTargetsExactly) {
  JointCommand command{};
  ASSERT_EQ(decode_joint_command(kCommandCsp, NodeId{0x10}, command), CodecStatus::ok);
  EXPECT_EQ(command.controlword, 0x000F);
  EXPECT_EQ(command.mode, OperationMode::cyclic_synchronous_position);
  EXPECT_EQ(command.target_position_rad, kCspTargets);
  EXPECT_EQ(command.target_velocity_rad_per_s, (std::array<double, 6>{}));
}

TEST(CanopenJointCommand, Csv_BothWays) {
  JointCommand command{};
  command.controlword = 0x000F;
  command.mode = OperationMode::cyclic_synchronous_velocity;
  command.target_velocity_rad_per_s = kCsvTargets;
  can::Frame frame{};
  ASSERT_EQ(encode_joint_command(NodeId{0x12}, command, frame), CodecStatus::ok);
  expect_frames_equal(frame, kCommandCsv);
  JointCommand decoded{};
  ASSERT_EQ(decode_joint_command(kCommandCsv, NodeId{0x12}, decoded), CodecStatus::ok);
  EXPECT_EQ(decoded.mode, OperationMode::cyclic_synchronous_velocity);
  EXPECT_EQ(decoded.target_velocity_rad_per_s, kCsvTargets);
  EXPECT_EQ(decoded.target_position_rad, (std::array<double, 6>{}));
}

TEST(CanopenJointCommand, Encode_Rounding_ToNearestMicroradian) {
  JointCommand command{};
  command.target_position_rad = {0.0000014, 0.0000016, -0.0000016, 0, 0, 0};
  can::Frame frame{};
  ASSERT_EQ(encode_joint_command(NodeId{0x10}, command, frame), CodecStatus::ok);
  JointCommand decoded{};
  ASSERT_EQ(decode_joint_command(frame, NodeId{0x10}, decoded), CodecStatus::ok);
  EXPECT_EQ(decoded.target_position_rad[0], 0.000001);
  EXPECT_EQ(decoded.target_position_rad[1], 0.000002);
  EXPECT_EQ(decoded.target_position_rad[2], -0.000002);
}

TEST(CanopenJointCommand, Encode_OutOfRangeOrNotFinite_RefusedFrameUntouched) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const double bad : {10.0000006, -10.0000006, 1e300, nan, inf, -inf}) {
    JointCommand command{};
    command.target_position_rad[4] = bad;
    can::Frame frame = sentinel_frame();
    EXPECT_EQ(encode_joint_command(NodeId{0x10}, command, frame), CodecStatus::value_out_of_range)
        << bad;
    expect_frame_is_sentinel(frame);
  }
  JointCommand velocity{};
  velocity.mode = OperationMode::cyclic_synchronous_velocity;
  velocity.target_velocity_rad_per_s[0] = 20.000001;
  can::Frame frame = sentinel_frame();
  EXPECT_EQ(encode_joint_command(NodeId{0x10}, velocity, frame), CodecStatus::value_out_of_range);
  JointCommand no_mode{};
  no_mode.mode = OperationMode::none;
  EXPECT_EQ(encode_joint_command(NodeId{0x10}, no_mode, frame), CodecStatus::value_out_of_range);
  EXPECT_EQ(encode_joint_command(NodeId{0}, JointCommand{}, frame), CodecStatus::bad_node_id);
  expect_frame_is_sentinel(frame);
}

TEST(CanopenJointCommand, Decode_BadFrames_RefusedOutputUntouched) {
  JointCommand untouched{};
  untouched.controlword = 0xBEEF;
  untouched.target_position_rad[0] = 4.2;
  JointCommand command = untouched;
  const NodeId node{0x10};
  EXPECT_EQ(decode_joint_command(kCommandCsp, NodeId{0x11}, command), CodecStatus::wrong_id);
  EXPECT_EQ(decode_joint_command(kCommandCsp, NodeId{0}, command), CodecStatus::bad_node_id);
  auto classic = kCommandCsp;
  classic.fd = false;
  EXPECT_EQ(decode_joint_command(classic, node, command), CodecStatus::wrong_format);
  auto extended = kCommandCsp;
  extended.extended = true;
  EXPECT_EQ(decode_joint_command(extended, node, command), CodecStatus::wrong_format);
  auto short_frame = kCommandCsp;
  short_frame.len = 24;
  EXPECT_EQ(decode_joint_command(short_frame, node, command), CodecStatus::wrong_length);
  auto bad_mode = kCommandCsp;
  bad_mode.data[2] = 0x01;  // profile position: not supported
  EXPECT_EQ(decode_joint_command(bad_mode, node, command), CodecStatus::value_out_of_range);
  auto too_far = kCommandCsp;
  too_far.data[4] = 0x7F;  // q0 = 0xFF67697F = -10000001 urad, beyond -10 rad
  EXPECT_EQ(decode_joint_command(too_far, node, command), CodecStatus::value_out_of_range);
  auto csv_too_fast = kCommandCsv;
  csv_too_fast.data[8] = 0x01;  // qd1 = 0x01312D01 = 20000001 urad/s
  EXPECT_EQ(decode_joint_command(csv_too_fast, NodeId{0x12}, command),
            CodecStatus::value_out_of_range);
  EXPECT_EQ(command.controlword, 0xBEEF);
  EXPECT_EQ(command.target_position_rad[0], 4.2);
}

TEST(CanopenJointCommand, Decode_ReservedBytesIgnored) {
  auto frame = kCommandCsp;
  frame.data[3] = 0xFF;
  frame.data[31] = 0xFF;
  JointCommand command{};
  EXPECT_EQ(decode_joint_command(frame, NodeId{0x10}, command), CodecStatus::ok);
}

TEST(CanopenJointFeedback, Encode_MatchesGolden) {
  can::Frame frame{};
  ASSERT_EQ(encode_joint_feedback(NodeId{0x11}, golden_feedback(), frame), CodecStatus::ok);
  expect_frames_equal(frame, kFeedback);
}

TEST(CanopenJointFeedback, Decode_Golden_GivesValuesExactly) {
  JointFeedback feedback{};
  ASSERT_EQ(decode_joint_feedback(kFeedback, NodeId{0x11}, feedback), CodecStatus::ok);
  const JointFeedback expected = golden_feedback();
  EXPECT_EQ(feedback.statusword, expected.statusword);
  EXPECT_EQ(feedback.mode_display, expected.mode_display);
  EXPECT_EQ(feedback.sync_counter, 240);
  EXPECT_EQ(feedback.position_rad, expected.position_rad);
  EXPECT_EQ(feedback.velocity_rad_per_s, expected.velocity_rad_per_s);
  EXPECT_EQ(feedback.following_error_rad, expected.following_error_rad);
}

TEST(CanopenJointFeedback, Encode_FollowingErrorBeyondInt16Range_Refused) {
  JointFeedback feedback = golden_feedback();
  feedback.following_error_rad[2] = 0.32768;  // 32768 counts: one past the int16 range
  can::Frame frame = sentinel_frame();
  EXPECT_EQ(encode_joint_feedback(NodeId{0x11}, feedback, frame), CodecStatus::value_out_of_range);
  feedback = golden_feedback();
  feedback.velocity_rad_per_s[5] = -20.0000006;
  EXPECT_EQ(encode_joint_feedback(NodeId{0x11}, feedback, frame), CodecStatus::value_out_of_range);
  feedback = golden_feedback();
  feedback.sync_counter = 241;  // above the CiA 301 maximum 240: no SYNC carries it
  EXPECT_EQ(encode_joint_feedback(NodeId{0x11}, feedback, frame), CodecStatus::value_out_of_range);
  feedback = golden_feedback();
  feedback.mode_display = static_cast<OperationMode>(3);
  EXPECT_EQ(encode_joint_feedback(NodeId{0x11}, feedback, frame), CodecStatus::value_out_of_range);
  EXPECT_EQ(encode_joint_feedback(NodeId{200}, golden_feedback(), frame), CodecStatus::bad_node_id);
  expect_frame_is_sentinel(frame);
}

TEST(CanopenJointFeedback, Decode_BadFrames_RefusedOutputUntouched) {
  JointFeedback untouched{};
  untouched.statusword = 0x1234;
  JointFeedback feedback = untouched;
  const NodeId node{0x11};
  EXPECT_EQ(decode_joint_feedback(kFeedback, NodeId{0x10}, feedback), CodecStatus::wrong_id);
  auto remote = kFeedback;
  remote.remote = true;
  EXPECT_EQ(decode_joint_feedback(remote, node, feedback), CodecStatus::wrong_format);
  auto short_frame = kFeedback;
  short_frame.len = 48;
  EXPECT_EQ(decode_joint_feedback(short_frame, node, feedback), CodecStatus::wrong_length);
  auto reserved_e = kFeedback;
  reserved_e.data[52] = 0x00;
  reserved_e.data[53] = 0x80;  // e0 = -32768: reserved count
  EXPECT_EQ(decode_joint_feedback(reserved_e, node, feedback), CodecStatus::value_out_of_range);
  auto bad_mode = kFeedback;
  bad_mode.data[2] = 0x07;
  EXPECT_EQ(decode_joint_feedback(bad_mode, node, feedback), CodecStatus::value_out_of_range);
  auto far_q = kFeedback;
  far_q.data[27] = 0x7F;  // q5 = 0x7F1E8480, far beyond 10 rad
  EXPECT_EQ(decode_joint_feedback(far_q, node, feedback), CodecStatus::value_out_of_range);
  auto bad_sync = kFeedback;
  bad_sync.data[3] = 0xF1;  // sync counter 241
  EXPECT_EQ(decode_joint_feedback(bad_sync, node, feedback), CodecStatus::value_out_of_range);
  auto fast_qd = kFeedback;
  fast_qd.data[51] = 0x02;  // qd5 = 0x02312D00 = 36777216 urad/s
  EXPECT_EQ(decode_joint_feedback(fast_qd, node, feedback), CodecStatus::value_out_of_range);
  EXPECT_EQ(feedback.statusword, 0x1234);
}

TEST(CanopenJointFeedback, ModeNone_Accepted) {
  JointFeedback feedback = golden_feedback();
  feedback.mode_display = OperationMode::none;
  can::Frame frame{};
  ASSERT_EQ(encode_joint_feedback(NodeId{0x11}, feedback, frame), CodecStatus::ok);
  EXPECT_EQ(frame.data[2], 0x00);
  JointFeedback decoded{};
  ASSERT_EQ(decode_joint_feedback(frame, NodeId{0x11}, decoded), CodecStatus::ok);
  EXPECT_EQ(decoded.mode_display, OperationMode::none);
}

TEST(CanopenJointFeedback, SyncCounter_EachValueInByte3AndBack) {
  // Byte 3 alone carries the echo, every other byte stays the golden frame's: 0 (a SYNC
  // without counter), 1 (the lowest CiA 301 counter) and 123 = 0x7B (240 is the golden's own).
  for (const std::uint8_t counter : {std::uint8_t{0}, std::uint8_t{1}, std::uint8_t{0x7B}}) {
    JointFeedback feedback = golden_feedback();
    feedback.sync_counter = counter;
    can::Frame expected = kFeedback;
    expected.data[3] = counter;
    can::Frame frame{};
    ASSERT_EQ(encode_joint_feedback(NodeId{0x11}, feedback, frame), CodecStatus::ok);
    expect_frames_equal(frame, expected);
    JointFeedback decoded{};
    ASSERT_EQ(decode_joint_feedback(expected, NodeId{0x11}, decoded), CodecStatus::ok);
    EXPECT_EQ(decoded.sync_counter, counter);
  }
}

}  // namespace
}  // namespace handrig::canopen
