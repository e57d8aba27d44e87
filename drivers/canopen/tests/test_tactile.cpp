#include "handrig/canopen/tactile.hpp"

#include <gtest/gtest.h>

#include "golden.hpp"

namespace handrig::canopen {
namespace {

using testing::expect_frame_is_sentinel;
using testing::expect_frames_equal;
using testing::golden_frame;
using testing::sentinel_frame;

const NodeId kNode{0x30};

// The golden scan: taxel k holds count k (0..255), scan counter 7, scan overrun flagged,
// sampled at the SYNC with counter 9.
TactileScan golden_scan() {
  TactileScan scan{};
  scan.scan_counter = 7;
  scan.sync_counter = 9;
  for (std::size_t k = 0; k < kTaxelsPerScan; ++k) scan.taxels[k] = static_cast<std::uint8_t>(k);
  scan.status.scan_overrun = true;
  return scan;
}

// DBC BO_ 432 (0x1B0) Tactile_F0, FD, multiplexed on FrameIndex 0|8:
// frame 0 (m0, 64 bytes): FrameIndex = 0, ScanCounter 8|8 = 7, Taxel_000..061 at 16+8k|8 = k.
const can::Frame kFrame0 = golden_frame(
    0x1B0, true,
    {0x00, 0x07, 0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09, 0x0A, 0x0B, 0x0C, 0x0D,
     0x0E, 0x0F, 0x10, 0x11, 0x12, 0x13, 0x14, 0x15, 0x16, 0x17, 0x18, 0x19, 0x1A, 0x1B, 0x1C, 0x1D,
     0x1E, 0x1F, 0x20, 0x21, 0x22, 0x23, 0x24, 0x25, 0x26, 0x27, 0x28, 0x29, 0x2A, 0x2B, 0x2C, 0x2D,
     0x2E, 0x2F, 0x30, 0x31, 0x32, 0x33, 0x34, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3A, 0x3B, 0x3C, 0x3D});
// frame 4 (m4, 16 bytes): FrameIndex = 4, ScanCounter = 7, Taxel_248..255 = 0xF8..0xFF,
// TaxelFault m4 80|1 = 0, ScanOverrun m4 81|1 = 1: bytes 10..11 = 0x0002 -> 02 00,
// SyncCounter m4 96|8 = 9 -> 09, reserved bytes 13..15 -> 00 00 00.
const can::Frame kFrame4 = golden_frame(0x1B0, true,
                                        {0x04, 0x07, 0xF8, 0xF9, 0xFA, 0xFB, 0xFC, 0xFD, 0xFE, 0xFF,
                                         0x02, 0x00, 0x09, 0x00, 0x00, 0x00});

can::Frame encoded(const TactileScan& scan, std::size_t index) {
  can::Frame frame{};
  EXPECT_EQ(encode_tactile_frame(kNode, scan, index, frame), CodecStatus::ok);
  return frame;
}

TEST(CanopenTactile, Encode_FirstAndLastFrame_MatchGolden) {
  expect_frames_equal(encoded(golden_scan(), 0), kFrame0);
  expect_frames_equal(encoded(golden_scan(), 4), kFrame4);
}

TEST(CanopenTactile, Encode_MiddleFrame_CarriesItsTaxels) {
  const can::Frame frame = encoded(golden_scan(), 2);
  EXPECT_EQ(frame.len, 64);
  EXPECT_EQ(frame.data[0], 2);
  EXPECT_EQ(frame.data[1], 7);
  EXPECT_EQ(frame.data[2], 124);   // taxel 62 * 2
  EXPECT_EQ(frame.data[63], 185);  // taxel 124 + 61
}

TEST(CanopenTactile, Decode_Golden) {
  TactileFramePayload payload{};
  ASSERT_EQ(decode_tactile_frame(kFrame0, kNode, payload), CodecStatus::ok);
  EXPECT_EQ(payload.frame_index, 0);
  EXPECT_EQ(payload.scan_counter, 7);
  EXPECT_EQ(payload.taxel_count, 62);
  EXPECT_EQ(payload.taxels[61], 61);
  EXPECT_EQ(payload.status, TactileStatus{});
  EXPECT_EQ(payload.sync_counter, 0);  // only frame 4 carries it
  ASSERT_EQ(decode_tactile_frame(kFrame4, kNode, payload), CodecStatus::ok);
  EXPECT_EQ(payload.frame_index, 4);
  EXPECT_EQ(payload.taxel_count, 8);
  EXPECT_EQ(payload.taxels[0], 0xF8);
  EXPECT_EQ(payload.taxels[7], 0xFF);
  EXPECT_TRUE(payload.status.scan_overrun);
  EXPECT_FALSE(payload.status.taxel_fault);
  EXPECT_EQ(payload.sync_counter, 9);
}

TEST(CanopenTactile, LastFrame_ReservedBytesIgnoredSyncCounterRangeChecked) {
  auto reserved = kFrame4;
  reserved.data[13] = 0xFF;
  reserved.data[15] = 0x5A;
  TactileFramePayload payload{};
  ASSERT_EQ(decode_tactile_frame(reserved, kNode, payload), CodecStatus::ok);
  EXPECT_EQ(payload.sync_counter, 9);
  auto beyond = kFrame4;
  beyond.data[12] = 0xF1;  // 241: no SYNC carries it
  EXPECT_EQ(decode_tactile_frame(beyond, kNode, payload), CodecStatus::value_out_of_range);
  TactileScan scan = golden_scan();
  scan.sync_counter = 241;
  can::Frame frame = sentinel_frame();
  EXPECT_EQ(encode_tactile_frame(kNode, scan, 4, frame), CodecStatus::value_out_of_range);
  expect_frame_is_sentinel(frame);
  // Frames 0..3 do not carry it, so they encode whatever the scan says.
  EXPECT_EQ(encode_tactile_frame(kNode, scan, 0, frame), CodecStatus::ok);
}

TEST(CanopenTactile, Encode_BadIndexOrNode_RefusedFrameUntouched) {
  can::Frame frame = sentinel_frame();
  EXPECT_EQ(encode_tactile_frame(kNode, golden_scan(), 5, frame), CodecStatus::bad_frame_index);
  EXPECT_EQ(encode_tactile_frame(NodeId{0}, golden_scan(), 0, frame), CodecStatus::bad_node_id);
  expect_frame_is_sentinel(frame);
}

TEST(CanopenTactile, Decode_BadFrames_RefusedOutputUntouched) {
  TactileFramePayload payload{};
  payload.scan_counter = 99;
  EXPECT_EQ(decode_tactile_frame(kFrame0, NodeId{0x31}, payload), CodecStatus::wrong_id);
  EXPECT_EQ(decode_tactile_frame(kFrame0, NodeId{0}, payload), CodecStatus::bad_node_id);
  auto classic = kFrame0;
  classic.fd = false;
  EXPECT_EQ(decode_tactile_frame(classic, kNode, payload), CodecStatus::wrong_format);
  EXPECT_EQ(decode_tactile_frame(golden_frame(0x1B0, true, {0x00}), kNode, payload),
            CodecStatus::wrong_length);
  auto bad_index = kFrame0;
  bad_index.data[0] = 5;
  EXPECT_EQ(decode_tactile_frame(bad_index, kNode, payload), CodecStatus::bad_frame_index);
  auto last_index_full_length = kFrame0;
  last_index_full_length.data[0] = 4;  // frame 4 must be 16 bytes
  EXPECT_EQ(decode_tactile_frame(last_index_full_length, kNode, payload), CodecStatus::wrong_length);
  auto first_index_short = kFrame4;
  first_index_short.data[0] = 0;  // frames 0..3 must be 64 bytes
  EXPECT_EQ(decode_tactile_frame(first_index_short, kNode, payload), CodecStatus::wrong_length);
  auto old_layout = kFrame4;
  old_layout.len = 12;  // frame 4 before the SYNC counter echo
  EXPECT_EQ(decode_tactile_frame(old_layout, kNode, payload), CodecStatus::wrong_length);
  EXPECT_EQ(payload.scan_counter, 99);
}

TEST(CanopenTactileAssembler, AllFramesInOrder_CompleteScan) {
  TactileScanAssembler assembler;
  const TactileScan scan = golden_scan();
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(assembler.add(encoded(scan, i), kNode).status, TactileAssemblyStatus::frame_accepted);
  }
  const TactileAssemblyReport report = assembler.add(encoded(scan, 4), kNode);
  EXPECT_EQ(report.status, TactileAssemblyStatus::scan_complete);
  EXPECT_EQ(report.scan_counter, 7);
  EXPECT_EQ(assembler.completed_scan().taxels, scan.taxels);
  EXPECT_EQ(assembler.completed_scan().status, scan.status);
  EXPECT_EQ(assembler.completed_scan().sync_counter, 9);  // from frame 4
  EXPECT_FALSE(assembler.scan_in_progress());
  EXPECT_EQ(assembler.expire().status, TactileAssemblyStatus::nothing_pending);
}

TEST(CanopenTactileAssembler, OutOfOrder_StillComplete) {
  TactileScanAssembler assembler;
  const TactileScan scan = golden_scan();
  for (const std::size_t i : {3U, 0U, 4U, 1U}) (void)assembler.add(encoded(scan, i), kNode);
  EXPECT_EQ(assembler.add(encoded(scan, 2), kNode).status, TactileAssemblyStatus::scan_complete);
  EXPECT_EQ(assembler.completed_scan().taxels, scan.taxels);
}

TEST(CanopenTactileAssembler, PeriodEndsEarly_IncompleteWithMissingFrames) {
  TactileScanAssembler assembler;
  const TactileScan scan = golden_scan();
  (void)assembler.add(encoded(scan, 0), kNode);
  (void)assembler.add(encoded(scan, 2), kNode);
  const TactileAssemblyReport report = assembler.expire();
  EXPECT_EQ(report.status, TactileAssemblyStatus::incomplete_scan);
  EXPECT_EQ(report.scan_counter, 7);
  EXPECT_EQ(report.missing_frames, 0b11010);  // frames 1, 3, 4
  EXPECT_FALSE(assembler.scan_in_progress());
}

TEST(CanopenTactileAssembler, FrameOfNextScanBeforeCompletion_MixedScanDropped) {
  TactileScanAssembler assembler;
  TactileScan first = golden_scan();
  TactileScan second = golden_scan();
  second.scan_counter = 8;
  second.taxels.fill(0x11);
  (void)assembler.add(encoded(first, 0), kNode);
  (void)assembler.add(encoded(first, 1), kNode);
  const TactileAssemblyReport mixed = assembler.add(encoded(second, 2), kNode);
  EXPECT_EQ(mixed.status, TactileAssemblyStatus::mixed_scan);
  EXPECT_EQ(mixed.scan_counter, 7);
  EXPECT_EQ(mixed.missing_frames, 0b11100);
  // The second scan goes on from its frame 2 and, once whole, holds none of the first's taxels.
  for (const std::size_t i : {0U, 1U, 3U}) {
    EXPECT_EQ(assembler.add(encoded(second, i), kNode).status,
              TactileAssemblyStatus::frame_accepted);
  }
  EXPECT_EQ(assembler.add(encoded(second, 4), kNode).status, TactileAssemblyStatus::scan_complete);
  EXPECT_EQ(assembler.completed_scan().scan_counter, 8);
  EXPECT_EQ(assembler.completed_scan().taxels, second.taxels);
}

TEST(CanopenTactileAssembler, DuplicateFrame_IgnoredAndReported) {
  TactileScanAssembler assembler;
  TactileScan scan = golden_scan();
  (void)assembler.add(encoded(scan, 0), kNode);
  TactileScan altered = scan;
  altered.taxels[0] = 0xEE;
  const TactileAssemblyReport duplicate = assembler.add(encoded(altered, 0), kNode);
  EXPECT_EQ(duplicate.status, TactileAssemblyStatus::duplicate_frame);
  for (std::size_t i = 1; i < kTactileFramesPerScan; ++i) (void)assembler.add(encoded(scan, i), kNode);
  EXPECT_EQ(assembler.completed_scan().taxels[0], 0);  // the first copy was kept
}

TEST(CanopenTactileAssembler, BadFrame_ReportedWithCodecStatusAndIgnored) {
  TactileScanAssembler assembler;
  auto bad = kFrame0;
  bad.data[0] = 9;
  const TactileAssemblyReport report = assembler.add(bad, kNode);
  EXPECT_EQ(report.status, TactileAssemblyStatus::bad_frame);
  EXPECT_EQ(report.codec_status, CodecStatus::bad_frame_index);
  EXPECT_FALSE(assembler.scan_in_progress());
  TactileFramePayload inconsistent{};
  inconsistent.frame_index = 1;
  inconsistent.taxel_count = 8;
  EXPECT_EQ(assembler.add(inconsistent).codec_status, CodecStatus::wrong_length);
  inconsistent.frame_index = 6;
  EXPECT_EQ(assembler.add(inconsistent).codec_status, CodecStatus::bad_frame_index);
  inconsistent.frame_index = 4;
  inconsistent.sync_counter = 241;  // no SYNC carries it
  EXPECT_EQ(assembler.add(inconsistent).codec_status, CodecStatus::value_out_of_range);
}

TEST(CanopenTactileAssembler, ScanCounterWrap_NotMixed) {
  TactileScanAssembler assembler;
  TactileScan scan = golden_scan();
  scan.scan_counter = 255;
  for (std::size_t i = 0; i < kTactileFramesPerScan; ++i) (void)assembler.add(encoded(scan, i), kNode);
  scan.scan_counter = 0;
  EXPECT_EQ(assembler.add(encoded(scan, 0), kNode).status, TactileAssemblyStatus::frame_accepted);
}

}  // namespace
}  // namespace handrig::canopen
