// The SDO server's state machine over a small dictionary, with every frame written by hand from
// CiA 301's layout (see test_sdo.cpp for the byte 0 arithmetic): expedited and segmented
// transfers both ways, every abort code the server sends, malformed and foreign frames.
#include "handrig/canopen/sdo_server.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <stdexcept>

#include "golden.hpp"

namespace handrig::canopen {
namespace {

using testing::expect_frame_is_sentinel;
using testing::expect_frames_equal;
using testing::golden_frame;
using testing::sentinel_frame;

constexpr NodeId kNode{5};
constexpr std::uint32_t kRequestId = 0x605;
constexpr std::uint32_t kResponseId = 0x585;

// 20 bytes: "handrig joint ctrl 0".
constexpr std::array<std::uint8_t, 20> kName{'h', 'a', 'n', 'd', 'r', 'i', 'g', ' ', 'j', 'o',
                                             'i', 'n', 't', ' ', 'c', 't', 'r', 'l', ' ', '0'};

can::Frame request(std::initializer_list<std::uint8_t> bytes) {
  return golden_frame(kRequestId, false, bytes);
}
can::Frame response_of(std::initializer_list<std::uint8_t> bytes) {
  return golden_frame(kResponseId, false, bytes);
}

// The abort the server must send: 80, index lo hi, sub, code little endian.
can::Frame abort_frame(std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  can::Frame f = golden_frame(kResponseId, false, {0x80, 0, 0, 0, 0, 0, 0, 0});
  f.data[1] = static_cast<std::uint8_t>(index & 0xFFU);
  f.data[2] = static_cast<std::uint8_t>(index >> 8U);
  f.data[3] = sub;
  for (std::size_t i = 0; i < 4; ++i) f.data[4 + i] = static_cast<std::uint8_t>(code >> (8U * i));
  return f;
}

// A device-like dictionary; the storage lives in the fixture.
struct Dictionary {
  std::array<std::uint8_t, 4> device_type{0x92, 0x01, 0x02, 0x00};  // 0x00020192
  std::array<std::uint8_t, 2> heartbeat{0x64, 0x00};                 // 100 ms
  std::array<std::uint8_t, 1> identity_count{1};
  std::array<std::uint8_t, 4> vendor{0x78, 0x56, 0x34, 0x12};
  std::array<std::uint8_t, 20> name{};
  std::uint32_t name_length{20};
  std::array<std::uint8_t, 32> blob{};
  std::uint32_t blob_length{0};
  std::array<std::uint8_t, 1> command{0};
  std::array<std::uint8_t, 2> limited{0, 0};  // integer16, -100..100
  std::array<std::uint8_t, 1> mode{8};        // refused by the device for values other than 8, 9
  std::array<BufferEntry, 10> table{};

  Dictionary() {
    std::memcpy(name.data(), kName.data(), kName.size());
    table = {{
        {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, device_type},
        {{0x1017, 0}, {SdoDataType::unsigned16, SdoAccess::read_write}, heartbeat},
        {{0x1018, 0}, {SdoDataType::unsigned8, SdoAccess::constant}, identity_count},
        {{0x1018, 1}, {SdoDataType::unsigned32, SdoAccess::read_only}, vendor},
        {{0x1008, 0}, {SdoDataType::visible_string, SdoAccess::constant, 20}, name, &name_length},
        {{0x2000, 0}, {SdoDataType::domain, SdoAccess::read_write, 32}, blob, &blob_length},
        {{0x2001, 0}, {SdoDataType::unsigned8, SdoAccess::write_only}, command},
        {{0x2002, 0}, {SdoDataType::integer16, SdoAccess::read_write, 0, -100, 100}, limited},
        {{0x2003, 0}, {SdoDataType::unsigned8, SdoAccess::read_write}, mode},
        {{0x2004, 0}, {SdoDataType::unsigned8, SdoAccess::read_write}, command},
    }};
  }
};

// The device's own refusals, beyond what the entry's description lets the server check:
// 0x2003 accepts only 8 and 9, 0x2004 cannot be written now, and a broken read of 0x2004.
class DeviceDictionary : public BufferObjectDictionary {
 public:
  using BufferObjectDictionary::BufferObjectDictionary;
  bool broken_read{false};

  std::uint32_t read(SdoMultiplexer multiplexer, std::span<std::uint8_t> out,
                     std::uint32_t& length) noexcept override {
    const std::uint32_t code = BufferObjectDictionary::read(multiplexer, out, length);
    if (broken_read && multiplexer == SdoMultiplexer{0x2004, 0}) length = 3;  // a u8 is 1 byte
    return code;
  }
  std::uint32_t write(SdoMultiplexer multiplexer,
                      std::span<const std::uint8_t> value) noexcept override {
    if (multiplexer == SdoMultiplexer{0x2003, 0} && value[0] != 8 && value[0] != 9) {
      return sdo_abort::value_range_exceeded;
    }
    if (multiplexer == SdoMultiplexer{0x2004, 0}) return sdo_abort::unsupported_access;
    return BufferObjectDictionary::write(multiplexer, value);
  }
};

class CanopenSdoServer : public ::testing::Test {
 protected:
  Dictionary storage{};
  DeviceDictionary dictionary{storage.table};
  SdoServer server{kNode, dictionary};

  // Sends one request and checks the response frame and the outcome.
  void exchange(const can::Frame& in, const can::Frame& expected, SdoOutcome outcome) {
    can::Frame out = sentinel_frame();
    const SdoServerStep step = server.on_request(in, out);
    EXPECT_EQ(step.outcome, outcome);
    EXPECT_TRUE(step.has_response());
    expect_frames_equal(out, expected);
  }
  void expect_abort(const can::Frame& in, std::uint16_t index, std::uint8_t sub,
                    std::uint32_t code) {
    can::Frame out = sentinel_frame();
    const SdoServerStep step = server.on_request(in, out);
    EXPECT_EQ(step.outcome, SdoOutcome::aborted);
    EXPECT_EQ(step.abort_code, code);
    expect_frames_equal(out, abort_frame(index, sub, code));
    EXPECT_EQ(server.state(), SdoServerState::idle);
  }
  void expect_silence(const can::Frame& in, CodecStatus status) {
    can::Frame out = sentinel_frame();
    const SdoServerStep step = server.on_request(in, out);
    EXPECT_EQ(step.outcome, SdoOutcome::ignored);
    EXPECT_EQ(step.status, status);
    EXPECT_FALSE(step.has_response());
    expect_frame_is_sentinel(out);
  }
};

// ---- Expedited ---------------------------------------------------------------------------

TEST_F(CanopenSdoServer, ExpeditedUpload_DeviceType_MatchesHandWorkedFrame) {
  // The brief's example: 0x1000 = 0x00020192 from node 5 is 585#4300100092010200.
  exchange(request({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}), SdoOutcome::completed);
  EXPECT_EQ(server.state(), SdoServerState::idle);
}

TEST_F(CanopenSdoServer, ExpeditedUpload_OneAndTwoByteEntries_SetN) {
  // 2 bytes: n = 2 -> 0x4B; 1 byte: n = 3 -> 0x4F. Unused data bytes are 0.
  exchange(request({0x40, 0x17, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x4B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}), SdoOutcome::completed);
  exchange(request({0x40, 0x18, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x4F, 0x18, 0x10, 0x00, 0x01, 0, 0, 0}), SdoOutcome::completed);
  exchange(request({0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}),
           response_of({0x43, 0x18, 0x10, 0x01, 0x78, 0x56, 0x34, 0x12}), SdoOutcome::completed);
}

TEST_F(CanopenSdoServer, ExpeditedDownload_TwoBytes_WrittenAndAcknowledged) {
  // 0x1017 := 250 (0x00FA): 2B 17 10 00 FA 00 00 00 -> 60 17 10 00 00 00 00 00.
  exchange(request({0x2B, 0x17, 0x10, 0x00, 0xFA, 0x00, 0, 0}),
           response_of({0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}), SdoOutcome::completed);
  EXPECT_EQ(storage.heartbeat[0], 0xFA);
  EXPECT_EQ(storage.heartbeat[1], 0x00);
}

TEST_F(CanopenSdoServer, ExpeditedDownload_SizeNotIndicated_TakesTheIntegersSize) {
  // 0x22: 4 bytes of unspecified size; a u16 entry takes the first 2.
  exchange(request({0x22, 0x17, 0x10, 0x00, 0x2C, 0x01, 0xEE, 0xEE}),
           response_of({0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}), SdoOutcome::completed);
  EXPECT_EQ(storage.heartbeat[0], 0x2C);  // 300
  EXPECT_EQ(storage.heartbeat[1], 0x01);
}

TEST_F(CanopenSdoServer, ExpeditedDownload_ToDomain_SetsItsLength) {
  // 3 bytes: n = 1 -> 0x27.
  exchange(request({0x27, 0x00, 0x20, 0x00, 0xAA, 0xBB, 0xCC, 0}),
           response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::completed);
  EXPECT_EQ(storage.blob_length, 3U);
  EXPECT_EQ(storage.blob[2], 0xCC);
}

// ---- Segmented ---------------------------------------------------------------------------

TEST_F(CanopenSdoServer, SegmentedUpload_TwentyByteString_TogglesAndLastSegment) {
  // Initiate: 41 08 10 00 14 00 00 00 (segmented, size 20).
  exchange(request({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0x00, 0x00, 0x00}), SdoOutcome::responded);
  EXPECT_EQ(server.state(), SdoServerState::segmented_upload);
  // Segment 1: request t = 0 (0x60) -> 00 + "handrig".
  exchange(request({0x60, 0, 0, 0, 0, 0, 0, 0}),
           response_of({0x00, 'h', 'a', 'n', 'd', 'r', 'i', 'g'}), SdoOutcome::responded);
  // Segment 2: t = 1 (0x70) -> 10 + " joint ".
  exchange(request({0x70, 0, 0, 0, 0, 0, 0, 0}),
           response_of({0x10, ' ', 'j', 'o', 'i', 'n', 't', ' '}), SdoOutcome::responded);
  // Segment 3: t = 0 -> 6 bytes, n = 1, c = 1: 000 0 001 1 = 0x03, "ctrl 0", one unused 0.
  exchange(request({0x60, 0, 0, 0, 0, 0, 0, 0}),
           response_of({0x03, 'c', 't', 'r', 'l', ' ', '0', 0x00}), SdoOutcome::completed);
  EXPECT_EQ(server.state(), SdoServerState::idle);
}

TEST_F(CanopenSdoServer, SegmentedUpload_EmptyValue_OneEmptyLastSegment) {
  // The domain is empty: 41 00 20 00 00 00 00 00, then 000 0 111 1 = 0x0F with no data.
  exchange(request({0x40, 0x00, 0x20, 0x00, 0, 0, 0, 0}),
           response_of({0x41, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::responded);
  exchange(request({0x60, 0, 0, 0, 0, 0, 0, 0}), response_of({0x0F, 0, 0, 0, 0, 0, 0, 0}),
           SdoOutcome::completed);
}

TEST_F(CanopenSdoServer, SegmentedDownload_TwentyBytes_WrittenWithToggles) {
  // Initiate 21 00 20 00 14 00 00 00 -> 60 00 20 00 ...
  exchange(request({0x21, 0x00, 0x20, 0x00, 0x14, 0, 0, 0}),
           response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::responded);
  EXPECT_EQ(server.state(), SdoServerState::segmented_download);
  // t = 0, 7 bytes: 0x00 -> ack 001 0 0000 = 0x20.
  exchange(request({0x00, 'h', 'a', 'n', 'd', 'r', 'i', 'g'}),
           response_of({0x20, 0, 0, 0, 0, 0, 0, 0}), SdoOutcome::responded);
  // t = 1: 0x10 -> ack 0x30.
  exchange(request({0x10, ' ', 'j', 'o', 'i', 'n', 't', ' '}),
           response_of({0x30, 0, 0, 0, 0, 0, 0, 0}), SdoOutcome::responded);
  // t = 0, 6 bytes, last: 0x03 -> ack 0x20; the value is written only now.
  EXPECT_EQ(storage.blob_length, 0U);
  exchange(request({0x03, 'c', 't', 'r', 'l', ' ', '0', 0x00}),
           response_of({0x20, 0, 0, 0, 0, 0, 0, 0}), SdoOutcome::completed);
  EXPECT_EQ(server.state(), SdoServerState::idle);
  ASSERT_EQ(storage.blob_length, 20U);
  for (std::size_t i = 0; i < kName.size(); ++i) EXPECT_EQ(storage.blob[i], kName[i]) << i;
}

TEST_F(CanopenSdoServer, SegmentedDownload_SizeNotIndicated_LengthFromTheSegments) {
  // 0x20: segmented, no size. One segment of 2 bytes, last: n = 5 -> 000 0 101 1 = 0x0B.
  exchange(request({0x20, 0x17, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}), SdoOutcome::responded);
  exchange(request({0x0B, 0x90, 0x01, 0, 0, 0, 0, 0}), response_of({0x20, 0, 0, 0, 0, 0, 0, 0}),
           SdoOutcome::completed);
  EXPECT_EQ(storage.heartbeat[0], 0x90);  // 400
  EXPECT_EQ(storage.heartbeat[1], 0x01);
}

// ---- Every abort code --------------------------------------------------------------------

TEST_F(CanopenSdoServer, ToggleNotAlternated_Upload_Aborts05030000) {
  exchange(request({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), SdoOutcome::responded);
  // The first segment request must carry t = 0; 0x70 carries 1.
  expect_abort(request({0x70, 0, 0, 0, 0, 0, 0, 0}), 0x1008, 0, 0x05030000);
}

TEST_F(CanopenSdoServer, ToggleNotAlternated_Download_Aborts05030000) {
  exchange(request({0x21, 0x00, 0x20, 0x00, 0x14, 0, 0, 0}),
           response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::responded);
  exchange(request({0x00, 1, 2, 3, 4, 5, 6, 7}), response_of({0x20, 0, 0, 0, 0, 0, 0, 0}),
           SdoOutcome::responded);
  // The second segment repeats t = 0.
  expect_abort(request({0x00, 1, 2, 3, 4, 5, 6, 7}), 0x2000, 0, 0x05030000);
  EXPECT_EQ(storage.blob_length, 0U);  // nothing written
}

TEST_F(CanopenSdoServer, Timeout_DuringTransfer_Aborts05040000_IdleIgnored) {
  can::Frame out = sentinel_frame();
  EXPECT_EQ(server.on_timeout(out).outcome, SdoOutcome::ignored);
  expect_frame_is_sentinel(out);
  exchange(request({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), SdoOutcome::responded);
  const SdoServerStep step = server.on_timeout(out);
  EXPECT_EQ(step.outcome, SdoOutcome::aborted);
  EXPECT_EQ(step.abort_code, 0x05040000U);
  expect_frames_equal(out, abort_frame(0x1008, 0, 0x05040000));
  EXPECT_EQ(server.state(), SdoServerState::idle);
}

TEST_F(CanopenSdoServer, CommandSpecifierNotValid_Aborts05040001) {
  // ccs 7.
  expect_abort(request({0xE0, 0x00, 0x10, 0x00, 0, 0, 0, 0}), 0x1000, 0, 0x05040001);
  // Block download and block upload initiates: block transfer is not implemented.
  expect_abort(request({0xC2, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), 0x1008, 0, 0x05040001);
  expect_abort(request({0xA0, 0x08, 0x10, 0x00, 0x7F, 0, 0, 0}), 0x1008, 0, 0x05040001);
  // A segment with no transfer in progress names no entry.
  expect_abort(request({0x60, 0, 0, 0, 0, 0, 0, 0}), 0, 0, 0x05040001);
  expect_abort(request({0x00, 1, 2, 3, 4, 5, 6, 7}), 0, 0, 0x05040001);
}

TEST_F(CanopenSdoServer, NewInitiateDuringTransfer_AbortsTheOld_ThenANewOneIsServed) {
  exchange(request({0x21, 0x00, 0x20, 0x00, 0x14, 0, 0, 0}),
           response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::responded);
  // An upload initiate in the middle of the download: the download's entry is named.
  expect_abort(request({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}), 0x2000, 0, 0x05040001);
  // The client starts afresh and is served.
  exchange(request({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}), SdoOutcome::completed);
  // The same during an upload, with an upload segment's opposite (a download segment).
  exchange(request({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), SdoOutcome::responded);
  expect_abort(request({0x00, 1, 2, 3, 4, 5, 6, 7}), 0x1008, 0, 0x05040001);
}

TEST_F(CanopenSdoServer, UnsupportedAccess_FromTheDevice_Aborts06010000) {
  expect_abort(request({0x2F, 0x04, 0x20, 0x00, 1, 0, 0, 0}), 0x2004, 0, 0x06010000);
}

TEST_F(CanopenSdoServer, ReadOfWriteOnly_Aborts06010001) {
  expect_abort(request({0x40, 0x01, 0x20, 0x00, 0, 0, 0, 0}), 0x2001, 0, 0x06010001);
}

TEST_F(CanopenSdoServer, WriteOfReadOnlyOrConstant_Aborts06010002) {
  expect_abort(request({0x23, 0x00, 0x10, 0x00, 1, 2, 3, 4}), 0x1000, 0, 0x06010002);  // const
  expect_abort(request({0x23, 0x18, 0x10, 0x01, 1, 2, 3, 4}), 0x1018, 1, 0x06010002);  // ro
  expect_abort(request({0x21, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), 0x1008, 0, 0x06010002);
  EXPECT_EQ(storage.device_type[0], 0x92);  // unchanged
}

TEST_F(CanopenSdoServer, ObjectDoesNotExist_Aborts06020000) {
  expect_abort(request({0x40, 0x00, 0x30, 0x00, 0, 0, 0, 0}), 0x3000, 0, 0x06020000);
  expect_abort(request({0x2F, 0x00, 0x30, 0x00, 1, 0, 0, 0}), 0x3000, 0, 0x06020000);
}

TEST_F(CanopenSdoServer, LengthMismatch_SegmentsDisagreeWithTheIndicatedSize_Aborts06070010) {
  // Announces 20 bytes, ends after 7 + 3.
  exchange(request({0x21, 0x00, 0x20, 0x00, 0x14, 0, 0, 0}),
           response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::responded);
  exchange(request({0x00, 1, 2, 3, 4, 5, 6, 7}), response_of({0x20, 0, 0, 0, 0, 0, 0, 0}),
           SdoOutcome::responded);
  // 3 bytes, last, t = 1: 0x10 | n = 4 -> 0x08 | c -> 0x19.
  expect_abort(request({0x19, 8, 9, 10, 0, 0, 0, 0}), 0x2000, 0, 0x06070010);
  EXPECT_EQ(storage.blob_length, 0U);
  // Announces 5 bytes, sends 7 in the first segment.
  exchange(request({0x21, 0x00, 0x20, 0x00, 0x05, 0, 0, 0}),
           response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::responded);
  expect_abort(request({0x00, 1, 2, 3, 4, 5, 6, 7}), 0x2000, 0, 0x06070010);
}

TEST_F(CanopenSdoServer, LengthTooHigh_Aborts06070012) {
  // 4 bytes (0x23) to the u16 0x1017.
  expect_abort(request({0x23, 0x17, 0x10, 0x00, 1, 2, 3, 4}), 0x1017, 0, 0x06070012);
  // 33 bytes announced for the 32-byte domain: refused at the initiate.
  expect_abort(request({0x21, 0x00, 0x20, 0x00, 0x21, 0, 0, 0}), 0x2000, 0, 0x06070012);
  // Size not indicated: refused at the segment that passes 32 bytes (the 5th: 35 bytes).
  exchange(request({0x20, 0x00, 0x20, 0x00, 0, 0, 0, 0}),
           response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::responded);
  for (std::uint8_t s = 0; s < 4; ++s) {
    const auto t = static_cast<std::uint8_t>((s % 2) << 4U);
    exchange(request({t, 1, 2, 3, 4, 5, 6, 7}),
             response_of({static_cast<std::uint8_t>(0x20 | t), 0, 0, 0, 0, 0, 0, 0}),
             SdoOutcome::responded);
  }
  expect_abort(request({0x00, 1, 2, 3, 4, 5, 6, 7}), 0x2000, 0, 0x06070012);
  EXPECT_EQ(storage.heartbeat[0], 0x64);
  EXPECT_EQ(storage.blob_length, 0U);
}

TEST_F(CanopenSdoServer, LengthTooLow_Aborts06070013) {
  // 1 byte (0x2F) to the u16 0x1017, expedited and as a segmented download announcing 1 byte.
  expect_abort(request({0x2F, 0x17, 0x10, 0x00, 1, 0, 0, 0}), 0x1017, 0, 0x06070013);
  expect_abort(request({0x21, 0x17, 0x10, 0x00, 0x01, 0, 0, 0}), 0x1017, 0, 0x06070013);
  EXPECT_EQ(storage.heartbeat[0], 0x64);
}

TEST_F(CanopenSdoServer, SubIndexDoesNotExist_Aborts06090011) {
  expect_abort(request({0x40, 0x18, 0x10, 0x05, 0, 0, 0, 0}), 0x1018, 5, 0x06090011);
}

TEST_F(CanopenSdoServer, ValueRangeExceeded_RefusedByTheDevice_Aborts06090030) {
  // 0x2003 takes 8 or 9: 7 lies inside the type's range but is not accepted.
  expect_abort(request({0x2F, 0x03, 0x20, 0x00, 7, 0, 0, 0}), 0x2003, 0, 0x06090030);
  exchange(request({0x2F, 0x03, 0x20, 0x00, 9, 0, 0, 0}),
           response_of({0x60, 0x03, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::completed);
  EXPECT_EQ(storage.mode[0], 9);
}

TEST_F(CanopenSdoServer, ValueTooHighOrTooLow_Aborts06090031And06090032) {
  // integer16 in -100..100: 101 = 0x0065; -101 = 0xFF9B (9B FF); 100 and -100 accepted.
  expect_abort(request({0x2B, 0x02, 0x20, 0x00, 0x65, 0x00, 0, 0}), 0x2002, 0, 0x06090031);
  expect_abort(request({0x2B, 0x02, 0x20, 0x00, 0x9B, 0xFF, 0, 0}), 0x2002, 0, 0x06090032);
  exchange(request({0x2B, 0x02, 0x20, 0x00, 0x9C, 0xFF, 0, 0}),
           response_of({0x60, 0x02, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::completed);
  EXPECT_EQ(storage.limited[0], 0x9C);
  EXPECT_EQ(storage.limited[1], 0xFF);
  exchange(request({0x2B, 0x02, 0x20, 0x00, 0x64, 0x00, 0, 0}),
           response_of({0x60, 0x02, 0x20, 0x00, 0, 0, 0, 0}), SdoOutcome::completed);
}

TEST_F(CanopenSdoServer, GeneralError_DictionaryReadsTheWrongLength_Aborts08000000) {
  dictionary.broken_read = true;
  expect_abort(request({0x40, 0x04, 0x20, 0x00, 0, 0, 0, 0}), 0x2004, 0, 0x08000000);
}

// ---- The client's abort, foreign and malformed frames ------------------------------------

TEST_F(CanopenSdoServer, ClientAbort_DropsTheTransfer_NoResponse) {
  exchange(request({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), SdoOutcome::responded);
  can::Frame out = sentinel_frame();
  const SdoServerStep step =
      server.on_request(request({0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}), out);
  EXPECT_EQ(step.outcome, SdoOutcome::abort_received);
  EXPECT_EQ(step.abort_code, 0x05040000U);
  EXPECT_FALSE(step.has_response());
  expect_frame_is_sentinel(out);
  EXPECT_EQ(server.state(), SdoServerState::idle);
}

TEST_F(CanopenSdoServer, MalformedOrForeignFrames_Ignored_TransferContinues) {
  exchange(request({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}),
           response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), SdoOutcome::responded);
  expect_silence(golden_frame(kRequestId, false, {0x60, 0, 0, 0, 0, 0, 0}), CodecStatus::wrong_length);
  expect_silence(golden_frame(kRequestId, true, {0x60, 0, 0, 0, 0, 0, 0, 0}), CodecStatus::wrong_format);
  expect_silence(golden_frame(0x606, false, {0x60, 0, 0, 0, 0, 0, 0, 0}), CodecStatus::wrong_id);
  expect_silence(golden_frame(0x606, false, {0x60}), CodecStatus::wrong_id);
  expect_silence(golden_frame(kResponseId, false, {0x60, 0, 0, 0, 0, 0, 0, 0}), CodecStatus::wrong_id);
  expect_silence(golden_frame(0x080, false, {0x01}), CodecStatus::wrong_id);
  EXPECT_EQ(server.state(), SdoServerState::segmented_upload);
  exchange(request({0x60, 0, 0, 0, 0, 0, 0, 0}),
           response_of({0x00, 'h', 'a', 'n', 'd', 'r', 'i', 'g'}), SdoOutcome::responded);
}

// ---- Set-up ------------------------------------------------------------------------------

TEST_F(CanopenSdoServer, Buffer_SizedFromTheLargestEntry) { EXPECT_EQ(server.buffer_size(), 32U); }

TEST(CanopenSdoServerSetup, InvalidNode_Throws) {
  Dictionary storage{};
  BufferObjectDictionary dictionary{storage.table};
  EXPECT_THROW(SdoServer(NodeId{0}, dictionary), std::invalid_argument);
  EXPECT_THROW(SdoServer(NodeId{128}, dictionary), std::invalid_argument);
}

TEST(CanopenSdoServerSetup, BadDictionaryTables_Throw) {
  std::array<std::uint8_t, 4> four{};
  std::array<std::uint8_t, 2> two{};
  std::uint32_t length = 0;
  std::uint32_t too_long = 5;
  const std::array<BufferEntry, 2> duplicate{{
      {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, four},
      {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, four},
  }};
  EXPECT_THROW(BufferObjectDictionary{duplicate}, std::invalid_argument);
  const std::array<BufferEntry, 1> wrong_size{
      {{{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, two}}};
  EXPECT_THROW(BufferObjectDictionary{wrong_size}, std::invalid_argument);
  const std::array<BufferEntry, 1> no_length{
      {{{0x1008, 0}, {SdoDataType::visible_string, SdoAccess::constant, 4}, four}}};
  EXPECT_THROW(BufferObjectDictionary{no_length}, std::invalid_argument);
  const std::array<BufferEntry, 1> over_max{
      {{{0x1008, 0}, {SdoDataType::visible_string, SdoAccess::constant, 4}, four, &too_long}}};
  EXPECT_THROW(BufferObjectDictionary{over_max}, std::invalid_argument);
  const std::array<BufferEntry, 1> no_max{
      {{{0x1008, 0}, {SdoDataType::domain, SdoAccess::read_write, 0}, {}, &length}}};
  EXPECT_THROW(BufferObjectDictionary{no_max}, std::invalid_argument);
  const std::array<BufferEntry, 1> inverted{
      {{{0x2000, 0}, {SdoDataType::integer16, SdoAccess::read_write, 0, 5, -5}, two}}};
  EXPECT_THROW(BufferObjectDictionary{inverted}, std::invalid_argument);
}

}  // namespace
}  // namespace handrig::canopen
