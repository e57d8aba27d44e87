// The SDO frame codecs against frames worked out by hand from CiA 301's layout: byte 0 is
// cs (bits 7..5) and its flags, bytes 1..2 the index little endian, byte 3 the sub-index,
// bytes 4..7 data / size / abort code; a segment is byte 0 then 7 data bytes.
#include "handrig/canopen/sdo.hpp"

#include <gtest/gtest.h>

#include <utility>

#include "golden.hpp"

namespace handrig::canopen {
namespace {

using testing::expect_frame_is_sentinel;
using testing::expect_frames_equal;
using testing::golden_frame;
using testing::sentinel_frame;

constexpr NodeId kNode5{5};

// Initiate upload request of 0x1000:00 to node 5: ccs 2 -> 010 0 0000 = 0x40, index 00 10.
const can::Frame kUploadRequest1000 =
    golden_frame(0x605, false, {0x40, 0x00, 0x10, 0x00, 0x00, 0x00, 0x00, 0x00});
// Its expedited response, 4 bytes 0x00020192: scs 2, n = 0, e = 1, s = 1 -> 0100 0011 = 0x43.
const can::Frame kUploadResponse1000 =
    golden_frame(0x585, false, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00});
// Expedited download of 2 bytes (0x0064 = 100) to 0x1017:00 of node 0x10: ccs 1 -> 001,
// n = 4 - 2 = 2 in bits 3..2 -> 1000, e = 1, s = 1 -> 0010 1011 = 0x2B.
const can::Frame kDownload1017 =
    golden_frame(0x610, false, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0x00, 0x00});
// Its response: scs 3 -> 0110 0000 = 0x60, the multiplexer echoed, bytes 4..7 reserved.
const can::Frame kDownloadAck1017 =
    golden_frame(0x590, false, {0x60, 0x17, 0x10, 0x00, 0x00, 0x00, 0x00, 0x00});
// Segmented download initiate of 20 bytes to 0x1008:00: ccs 1, e = 0, s = 1 -> 0x21, size 20.
const can::Frame kSegmentedDownloadInit =
    golden_frame(0x605, false, {0x21, 0x08, 0x10, 0x00, 0x14, 0x00, 0x00, 0x00});
// Download segment, toggle 1, 6 bytes, last: ccs 0, t = 1 -> 0x10, n = 1 -> 0x02, c = 1 -> 0x13.
const can::Frame kDownloadSegmentLast =
    golden_frame(0x605, false, {0x13, 'a', 'b', 'c', 'd', 'e', 'f', 0x00});
// Segmented upload initiate response, size 20: scs 2, e = 0, s = 1 -> 0x41.
const can::Frame kSegmentedUploadInit =
    golden_frame(0x585, false, {0x41, 0x08, 0x10, 0x00, 0x14, 0x00, 0x00, 0x00});
// Upload segment response, toggle 0, 7 bytes, more follow: 000 0 000 0 = 0x00.
const can::Frame kUploadSegment =
    golden_frame(0x585, false, {0x00, 'h', 'a', 'n', 'd', 'r', 'i', 'g'});
// Abort 0x2000:00 with "object does not exist" 0x06020000 (little endian 00 00 02 06).
const can::Frame kAbortNoObject =
    golden_frame(0x585, false, {0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06});

SdoMessage message_of(SdoCommand command, SdoMultiplexer multiplexer = {}) {
  SdoMessage m{};
  m.node = kNode5;
  m.command = command;
  m.multiplexer = multiplexer;
  return m;
}

TEST(CanopenSdo, EncodeRequests_MatchHandWorkedFrames) {
  can::Frame frame{};
  ASSERT_EQ(encode_sdo_request(message_of(SdoCommand::initiate_upload, {0x1000, 0}), frame),
            CodecStatus::ok);
  expect_frames_equal(frame, kUploadRequest1000);

  SdoMessage download = message_of(SdoCommand::initiate_download, {0x1017, 0});
  download.node = NodeId{0x10};
  download.expedited = true;
  download.size_indicated = true;
  download.data_length = 2;
  download.data = {0x64, 0x00};
  ASSERT_EQ(encode_sdo_request(download, frame), CodecStatus::ok);
  expect_frames_equal(frame, kDownload1017);

  SdoMessage segmented = message_of(SdoCommand::initiate_download, {0x1008, 0});
  segmented.size_indicated = true;
  segmented.size = 20;
  ASSERT_EQ(encode_sdo_request(segmented, frame), CodecStatus::ok);
  expect_frames_equal(frame, kSegmentedDownloadInit);

  SdoMessage segment = message_of(SdoCommand::download_segment);
  segment.toggle = true;
  segment.last_segment = true;
  segment.data_length = 6;
  segment.data = {'a', 'b', 'c', 'd', 'e', 'f'};
  ASSERT_EQ(encode_sdo_request(segment, frame), CodecStatus::ok);
  expect_frames_equal(frame, kDownloadSegmentLast);

  // Upload segment request, toggle 1: ccs 3 -> 011 1 0000 = 0x70.
  SdoMessage next = message_of(SdoCommand::upload_segment);
  next.toggle = true;
  ASSERT_EQ(encode_sdo_request(next, frame), CodecStatus::ok);
  expect_frames_equal(frame, golden_frame(0x605, false, {0x70, 0, 0, 0, 0, 0, 0, 0}));

  // Client abort of 0x1008:00, timeout 0x05040000: 80 08 10 00 00 00 04 05.
  SdoMessage abort = message_of(SdoCommand::abort_transfer, {0x1008, 0});
  abort.abort_code = sdo_abort::protocol_timed_out;
  ASSERT_EQ(encode_sdo_request(abort, frame), CodecStatus::ok);
  expect_frames_equal(frame,
                      golden_frame(0x605, false, {0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}));
}

TEST(CanopenSdo, EncodeExpeditedLengths_SetN) {
  // n = 4 - length in bits 3..2: 1 byte 0x2F, 3 bytes 0x27, 4 bytes 0x23; no size 0x22.
  can::Frame frame{};
  SdoMessage m = message_of(SdoCommand::initiate_download, {0x2000, 1});
  m.expedited = true;
  m.size_indicated = true;
  m.data = {0x11, 0x22, 0x33, 0x44};
  const std::pair<std::uint8_t, std::uint8_t> cases[] = {{1, 0x2F}, {3, 0x27}, {4, 0x23}};
  for (const auto& [length, byte0] : cases) {
    m.data_length = length;
    ASSERT_EQ(encode_sdo_request(m, frame), CodecStatus::ok);
    EXPECT_EQ(frame.data[0], byte0) << "length " << int{length};
    EXPECT_EQ(frame.data[3], 0x01);  // sub-index
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(frame.data[4 + i], i < length ? m.data[i] : 0);
  }
  m.size_indicated = false;
  m.data_length = 4;
  ASSERT_EQ(encode_sdo_request(m, frame), CodecStatus::ok);
  EXPECT_EQ(frame.data[0], 0x22);
}

TEST(CanopenSdo, EncodeResponses_MatchHandWorkedFrames) {
  can::Frame frame{};
  SdoMessage upload = message_of(SdoCommand::initiate_upload, {0x1000, 0});
  upload.expedited = true;
  upload.size_indicated = true;
  upload.data_length = 4;
  upload.data = {0x92, 0x01, 0x02, 0x00};
  ASSERT_EQ(encode_sdo_response(upload, frame), CodecStatus::ok);
  expect_frames_equal(frame, kUploadResponse1000);

  SdoMessage ack = message_of(SdoCommand::initiate_download, {0x1017, 0});
  ack.node = NodeId{0x10};
  ASSERT_EQ(encode_sdo_response(ack, frame), CodecStatus::ok);
  expect_frames_equal(frame, kDownloadAck1017);

  SdoMessage segmented = message_of(SdoCommand::initiate_upload, {0x1008, 0});
  segmented.size_indicated = true;
  segmented.size = 20;
  ASSERT_EQ(encode_sdo_response(segmented, frame), CodecStatus::ok);
  expect_frames_equal(frame, kSegmentedUploadInit);

  SdoMessage segment = message_of(SdoCommand::upload_segment);
  segment.data_length = 7;
  segment.data = {'h', 'a', 'n', 'd', 'r', 'i', 'g'};
  ASSERT_EQ(encode_sdo_response(segment, frame), CodecStatus::ok);
  expect_frames_equal(frame, kUploadSegment);

  // Download segment response, toggle 1: scs 1 -> 001 1 0000 = 0x30.
  SdoMessage segment_ack = message_of(SdoCommand::download_segment);
  segment_ack.toggle = true;
  ASSERT_EQ(encode_sdo_response(segment_ack, frame), CodecStatus::ok);
  expect_frames_equal(frame, golden_frame(0x585, false, {0x30, 0, 0, 0, 0, 0, 0, 0}));

  SdoMessage abort = message_of(SdoCommand::abort_transfer, {0x2000, 0});
  abort.abort_code = sdo_abort::object_does_not_exist;
  ASSERT_EQ(encode_sdo_response(abort, frame), CodecStatus::ok);
  expect_frames_equal(frame, kAbortNoObject);
}

TEST(CanopenSdo, DecodeRequests_GiveFields) {
  SdoMessage m{};
  ASSERT_EQ(decode_sdo_request(kDownload1017, m), CodecStatus::ok);
  EXPECT_EQ(m.node, NodeId{0x10});
  EXPECT_EQ(m.command, SdoCommand::initiate_download);
  EXPECT_EQ(m.multiplexer, (SdoMultiplexer{0x1017, 0}));
  EXPECT_TRUE(m.expedited);
  EXPECT_TRUE(m.size_indicated);
  EXPECT_EQ(m.data_length, 2);
  EXPECT_EQ(m.data[0], 0x64);
  EXPECT_EQ(m.data[1], 0x00);

  ASSERT_EQ(decode_sdo_request(kSegmentedDownloadInit, m), CodecStatus::ok);
  EXPECT_FALSE(m.expedited);
  EXPECT_TRUE(m.size_indicated);
  EXPECT_EQ(m.size, 20U);

  ASSERT_EQ(decode_sdo_request(kDownloadSegmentLast, m), CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::download_segment);
  EXPECT_TRUE(m.toggle);
  EXPECT_TRUE(m.last_segment);
  EXPECT_EQ(m.data_length, 6);
  EXPECT_EQ(m.data[5], 'f');

  ASSERT_EQ(decode_sdo_request(golden_frame(0x605, false, {0x70, 0, 0, 0, 0, 0, 0, 0}), m),
            CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::upload_segment);
  EXPECT_TRUE(m.toggle);

  // Expedited, size not indicated (0x22): the 4 bytes are the data.
  ASSERT_EQ(decode_sdo_request(golden_frame(0x605, false, {0x22, 0x00, 0x20, 0x01, 1, 2, 3, 4}), m),
            CodecStatus::ok);
  EXPECT_TRUE(m.expedited);
  EXPECT_FALSE(m.size_indicated);
  EXPECT_EQ(m.data_length, 4);
  EXPECT_EQ(m.data[3], 4);

  // Abort from the client: code 0x05040000 little endian.
  ASSERT_EQ(decode_sdo_request(golden_frame(0x605, false, {0x80, 0x08, 0x10, 0x00, 0x00, 0x00,
                                                           0x04, 0x05}),
                               m),
            CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::abort_transfer);
  EXPECT_EQ(m.abort_code, 0x05040000U);
  EXPECT_EQ(m.multiplexer, (SdoMultiplexer{0x1008, 0}));
}

TEST(CanopenSdo, DecodeResponses_GiveFields) {
  SdoMessage m{};
  ASSERT_EQ(decode_sdo_response(kUploadResponse1000, m), CodecStatus::ok);
  EXPECT_EQ(m.node, kNode5);
  EXPECT_EQ(m.command, SdoCommand::initiate_upload);
  EXPECT_EQ(m.data_length, 4);
  EXPECT_EQ(m.data[0], 0x92);
  EXPECT_EQ(m.data[2], 0x02);
  ASSERT_EQ(decode_sdo_response(kSegmentedUploadInit, m), CodecStatus::ok);
  EXPECT_FALSE(m.expedited);
  EXPECT_EQ(m.size, 20U);
  ASSERT_EQ(decode_sdo_response(kUploadSegment, m), CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::upload_segment);
  EXPECT_FALSE(m.toggle);
  EXPECT_FALSE(m.last_segment);
  EXPECT_EQ(m.data_length, 7);
  ASSERT_EQ(decode_sdo_response(kAbortNoObject, m), CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::abort_transfer);
  EXPECT_EQ(m.abort_code, sdo_abort::object_does_not_exist);
  ASSERT_EQ(decode_sdo_response(kDownloadAck1017, m), CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::initiate_download);
  EXPECT_EQ(m.node, NodeId{0x10});
}

TEST(CanopenSdo, BlockRequests_DecodedSoThatTheServerCanRefuseThem) {
  SdoMessage m{};
  // Block download initiate (ccs 6 -> 0xC0 with s, 0xC2) and block upload initiate (ccs 5 -> 0xA0).
  ASSERT_EQ(decode_sdo_request(golden_frame(0x605, false, {0xC2, 0x08, 0x10, 0, 20, 0, 0, 0}), m),
            CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::block_download);
  EXPECT_EQ(m.multiplexer, (SdoMultiplexer{0x1008, 0}));
  EXPECT_EQ(m.block_command_byte, 0xC2);
  ASSERT_EQ(decode_sdo_request(golden_frame(0x605, false, {0xA0, 0x08, 0x10, 0, 0x7F, 0, 0, 0}), m),
            CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::block_upload);
  can::Frame frame = sentinel_frame();
  EXPECT_EQ(encode_sdo_request(m, frame), CodecStatus::value_out_of_range);
  EXPECT_EQ(encode_sdo_response(m, frame), CodecStatus::value_out_of_range);
  expect_frame_is_sentinel(frame);
}

TEST(CanopenSdo, MalformedFrames_RefusedAndMessageUntouched) {
  SdoMessage m = message_of(SdoCommand::upload_segment, {0x1234, 0x56});
  const auto untouched = [&] {
    EXPECT_EQ(m.command, SdoCommand::upload_segment);
    EXPECT_EQ(m.multiplexer, (SdoMultiplexer{0x1234, 0x56}));
  };
  // 7 and 0 bytes: SDO frames are 8.
  EXPECT_EQ(decode_sdo_request(golden_frame(0x605, false, {0x40, 0x00, 0x10, 0x00, 0, 0, 0}), m),
            CodecStatus::wrong_length);
  EXPECT_EQ(decode_sdo_request(golden_frame(0x605, false, {}), m), CodecStatus::wrong_length);
  EXPECT_EQ(decode_sdo_response(golden_frame(0x585, false, {0x43, 0, 0x10, 0, 1, 2, 3}), m),
            CodecStatus::wrong_length);
  // Command specifier 7 (0xE0) is none; as a response, 5 and 6 (block) are not served either.
  EXPECT_EQ(decode_sdo_request(golden_frame(0x605, false, {0xE0, 0, 0x10, 0, 0, 0, 0, 0}), m),
            CodecStatus::value_out_of_range);
  EXPECT_EQ(decode_sdo_response(golden_frame(0x585, false, {0xE0, 0, 0x10, 0, 0, 0, 0, 0}), m),
            CodecStatus::value_out_of_range);
  EXPECT_EQ(decode_sdo_response(golden_frame(0x585, false, {0xA4, 0, 0x10, 0, 0, 0, 0, 0}), m),
            CodecStatus::value_out_of_range);
  // A response id given to the request decoder and the reverse; node 0; a PDO.
  EXPECT_EQ(decode_sdo_request(kUploadResponse1000, m), CodecStatus::wrong_id);
  EXPECT_EQ(decode_sdo_response(kUploadRequest1000, m), CodecStatus::wrong_id);
  EXPECT_EQ(decode_sdo_request(golden_frame(0x600, false, {0x40, 0, 0x10, 0, 0, 0, 0, 0}), m),
            CodecStatus::wrong_id);
  EXPECT_EQ(decode_sdo_request(golden_frame(0x205, false, {0x40, 0, 0x10, 0, 0, 0, 0, 0}), m),
            CodecStatus::wrong_id);
  // FD, remote, extended.
  EXPECT_EQ(decode_sdo_request(golden_frame(0x605, true, {0x40, 0, 0x10, 0, 0, 0, 0, 0}), m),
            CodecStatus::wrong_format);
  can::Frame remote = kUploadRequest1000;
  remote.remote = true;
  EXPECT_EQ(decode_sdo_request(remote, m), CodecStatus::wrong_format);
  can::Frame extended = kUploadRequest1000;
  extended.extended = true;
  EXPECT_EQ(decode_sdo_request(extended, m), CodecStatus::wrong_format);
  untouched();
}

TEST(CanopenSdo, ReservedBits_IgnoredOnDecode) {
  // Bit 4 of an initiate, n without e and s, and the reserved bytes of an upload request.
  SdoMessage m{};
  ASSERT_EQ(decode_sdo_request(golden_frame(0x605, false, {0x5C, 0x00, 0x10, 0x00, 9, 9, 9, 9}), m),
            CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::initiate_upload);
  EXPECT_EQ(m.multiplexer, (SdoMultiplexer{0x1000, 0}));
  ASSERT_EQ(decode_sdo_request(golden_frame(0x605, false, {0x3C, 0x08, 0x10, 0x00, 0, 0, 0, 0}), m),
            CodecStatus::ok);
  EXPECT_EQ(m.command, SdoCommand::initiate_download);
  EXPECT_FALSE(m.expedited);
  EXPECT_FALSE(m.size_indicated);
}

TEST(CanopenSdo, EncodeBadInput_Refused) {
  can::Frame frame = sentinel_frame();
  SdoMessage m = message_of(SdoCommand::initiate_download, {0x1000, 0});
  m.expedited = true;
  m.size_indicated = true;
  m.data_length = 0;  // expedited carries 1..4 bytes
  EXPECT_EQ(encode_sdo_request(m, frame), CodecStatus::value_out_of_range);
  m.data_length = 5;
  EXPECT_EQ(encode_sdo_request(m, frame), CodecStatus::value_out_of_range);
  m.size_indicated = false;
  m.data_length = 2;  // without the size: 4
  EXPECT_EQ(encode_sdo_request(m, frame), CodecStatus::value_out_of_range);
  SdoMessage segment = message_of(SdoCommand::download_segment);
  segment.data_length = 8;
  EXPECT_EQ(encode_sdo_request(segment, frame), CodecStatus::value_out_of_range);
  segment.command = SdoCommand::upload_segment;
  EXPECT_EQ(encode_sdo_response(segment, frame), CodecStatus::value_out_of_range);
  SdoMessage nobody = message_of(SdoCommand::initiate_upload);
  nobody.node = NodeId{0};
  EXPECT_EQ(encode_sdo_request(nobody, frame), CodecStatus::bad_node_id);
  nobody.node = NodeId{128};
  EXPECT_EQ(encode_sdo_response(nobody, frame), CodecStatus::bad_node_id);
  expect_frame_is_sentinel(frame);
}

TEST(CanopenSdo, AbortCodes_AreTheCiA301Values) {
  // CiA 301 "SDO abort codes", written out here as the table gives them.
  EXPECT_EQ(sdo_abort::toggle_bit_not_alternated, 0x05030000U);
  EXPECT_EQ(sdo_abort::protocol_timed_out, 0x05040000U);
  EXPECT_EQ(sdo_abort::command_specifier_not_valid, 0x05040001U);
  EXPECT_EQ(sdo_abort::unsupported_access, 0x06010000U);
  EXPECT_EQ(sdo_abort::read_of_write_only, 0x06010001U);
  EXPECT_EQ(sdo_abort::write_of_read_only, 0x06010002U);
  EXPECT_EQ(sdo_abort::object_does_not_exist, 0x06020000U);
  EXPECT_EQ(sdo_abort::length_mismatch, 0x06070010U);
  EXPECT_EQ(sdo_abort::length_too_high, 0x06070012U);
  EXPECT_EQ(sdo_abort::length_too_low, 0x06070013U);
  EXPECT_EQ(sdo_abort::sub_index_does_not_exist, 0x06090011U);
  EXPECT_EQ(sdo_abort::value_range_exceeded, 0x06090030U);
  EXPECT_EQ(sdo_abort::value_too_high, 0x06090031U);
  EXPECT_EQ(sdo_abort::value_too_low, 0x06090032U);
  EXPECT_EQ(sdo_abort::general_error, 0x08000000U);
}

// The texts of CiA 301's table "SDO abort codes", written out here from the table (as
// python-canopen's SdoAbortedError.CODES quotes it), not taken from the code.
TEST(CanopenSdo, DescribeAbort_TheFifteenCodes_CiA301Texts) {
  EXPECT_STREQ(describe_sdo_abort(0x05030000), "toggle bit not alternated");
  EXPECT_STREQ(describe_sdo_abort(0x05040000), "SDO protocol timed out");
  EXPECT_STREQ(describe_sdo_abort(0x05040001), "client/server command specifier not valid or unknown");
  EXPECT_STREQ(describe_sdo_abort(0x06010000), "unsupported access to an object");
  EXPECT_STREQ(describe_sdo_abort(0x06010001), "attempt to read a write only object");
  EXPECT_STREQ(describe_sdo_abort(0x06010002), "attempt to write a read only object");
  EXPECT_STREQ(describe_sdo_abort(0x06020000), "object does not exist in the object dictionary");
  EXPECT_STREQ(describe_sdo_abort(0x06070010),
               "data type does not match, length of service parameter does not match");
  EXPECT_STREQ(describe_sdo_abort(0x06070012),
               "data type does not match, length of service parameter too high");
  EXPECT_STREQ(describe_sdo_abort(0x06070013),
               "data type does not match, length of service parameter too low");
  EXPECT_STREQ(describe_sdo_abort(0x06090011), "sub-index does not exist");
  EXPECT_STREQ(describe_sdo_abort(0x06090030), "invalid value for parameter (download only)");
  EXPECT_STREQ(describe_sdo_abort(0x06090031), "value of parameter written too high (download only)");
  EXPECT_STREQ(describe_sdo_abort(0x06090032), "value of parameter written too low (download only)");
  EXPECT_STREQ(describe_sdo_abort(0x08000000), "general error");
}

TEST(CanopenSdo, DescribeAbort_OtherCiA301CodesAndUnknown) {
  EXPECT_STREQ(describe_sdo_abort(0x06040041), "object cannot be mapped to the PDO");
  EXPECT_STREQ(describe_sdo_abort(0x08000022),
               "data cannot be transferred or stored to the application because of the present "
               "device state");
  EXPECT_STREQ(describe_sdo_abort(0), "unknown abort code");
  EXPECT_STREQ(describe_sdo_abort(0x12345678), "unknown abort code");
}

}  // namespace
}  // namespace handrig::canopen
