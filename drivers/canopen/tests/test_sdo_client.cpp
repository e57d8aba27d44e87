// The SDO client's state machine. Two kinds of checks:
// * against the real SdoServer over a BufferObjectDictionary, in a pure loop (each frame the
//   one sends is handed to the other): expedited and segmented transfers both ways for values
//   of 0..40 bytes, and every abort code the server sends passed on to the caller. The expected
//   values are the dictionary's storage and CiA 301's frame counts, not the client's output.
// * against server frames written by hand from CiA 301's layout (byte 0 arithmetic as in
//   test_sdo.cpp): the client's own frames byte by byte, and its own aborts (toggle, wrong
//   entry, wrong command, too long, timeout).
#include "handrig/canopen/sdo_client.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "golden.hpp"
#include "handrig/canopen/sdo_server.hpp"

namespace handrig::canopen {
namespace {

using testing::expect_frame_is_sentinel;
using testing::expect_frames_equal;
using testing::golden_frame;
using testing::sentinel_frame;

constexpr NodeId kNode{5};
constexpr std::uint32_t kRequestId = 0x605;
constexpr std::uint32_t kResponseId = 0x585;

can::Frame request_of(std::initializer_list<std::uint8_t> bytes) {
  return golden_frame(kRequestId, false, bytes);
}
can::Frame response_of(std::initializer_list<std::uint8_t> bytes) {
  return golden_frame(kResponseId, false, bytes);
}

// One fixture for both kinds: the real server over a device-like dictionary, and a client
// whose buffer holds 64 bytes.

struct Dictionary {
  std::array<std::uint8_t, 4> device_type{0x92, 0x01, 0x02, 0x00};  // 0x00020192
  std::array<std::uint8_t, 2> heartbeat{0x64, 0x00};                 // 100 ms
  std::array<std::uint8_t, 1> identity_count{1};
  std::array<std::uint8_t, 4> vendor{0x78, 0x56, 0x34, 0x12};
  std::array<std::uint8_t, 40> blob{};
  std::uint32_t blob_length{0};
  std::array<std::uint8_t, 1> command{0};
  std::array<std::uint8_t, 2> limited{0, 0};  // integer16, -100..100
  std::array<std::uint8_t, 1> mode{8};        // the device accepts 8 and 9 only
  std::array<std::uint8_t, 1> locked{0};      // the device refuses every write now
  std::array<BufferEntry, 10> table{};

  Dictionary() {
    table = {{
        {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, device_type},
        {{0x1017, 0}, {SdoDataType::unsigned16, SdoAccess::read_write}, heartbeat},
        {{0x1018, 0}, {SdoDataType::unsigned8, SdoAccess::constant}, identity_count},
        {{0x1018, 1}, {SdoDataType::unsigned32, SdoAccess::read_only}, vendor},
        {{0x2000, 0}, {SdoDataType::domain, SdoAccess::read_write, 40}, blob, &blob_length},
        {{0x2001, 0}, {SdoDataType::unsigned8, SdoAccess::write_only}, command},
        {{0x2002, 0}, {SdoDataType::integer16, SdoAccess::read_write, 0, -100, 100}, limited},
        {{0x2003, 0}, {SdoDataType::unsigned8, SdoAccess::read_write}, mode},
        {{0x2004, 0}, {SdoDataType::unsigned8, SdoAccess::read_write}, locked},
        {{0x2005, 0}, {SdoDataType::unsigned8, SdoAccess::read_write}, locked},
    }};
  }
};

// The device's own refusals: 0x2003 takes 8 or 9 only, 0x2004 cannot be written now, and 0x2005
// reads back with a broken length (the server then aborts with general_error).
class DeviceDictionary : public BufferObjectDictionary {
 public:
  using BufferObjectDictionary::BufferObjectDictionary;
  std::uint32_t read(SdoMultiplexer multiplexer, std::span<std::uint8_t> out,
                     std::uint32_t& length) noexcept override {
    const std::uint32_t code = BufferObjectDictionary::read(multiplexer, out, length);
    if (multiplexer == SdoMultiplexer{0x2005, 0}) length = 3;  // a u8 is 1 byte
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

class CanopenSdoClient : public ::testing::Test {
 protected:
  Dictionary storage{};
  DeviceDictionary dictionary{storage.table};
  SdoServer server{kNode, dictionary};
  SdoClient client{64};
  int requests_sent{0};  // frames client -> server, the first included

  // Hands frames back and forth until the client says the transfer is over.
  SdoClientStep run(can::Frame request) {
    for (int guard = 0; guard < 100; ++guard) {
      ++requests_sent;
      can::Frame response{};
      const SdoServerStep served = server.on_request(request, response);
      if (!served.has_response()) {
        ADD_FAILURE() << "the server did not answer";
        return {};
      }
      const SdoClientStep step = client.on_response(response, request);
      if (!step.has_request() || step.outcome == SdoClientOutcome::aborted_by_client) return step;
    }
    ADD_FAILURE() << "the transfer did not end";
    return {};
  }
  SdoClientStep upload(SdoMultiplexer multiplexer) {
    can::Frame request{};
    EXPECT_EQ(client.start_upload(kNode, multiplexer, request), CodecStatus::ok);
    return run(request);
  }
  SdoClientStep download(SdoMultiplexer multiplexer, std::span<const std::uint8_t> value) {
    can::Frame request{};
    EXPECT_EQ(client.start_download(kNode, multiplexer, value, request), CodecStatus::ok);
    return run(request);
  }
  void expect_server_abort(const SdoClientStep& step, std::uint32_t code) {
    EXPECT_EQ(step.outcome, SdoClientOutcome::aborted_by_server);
    EXPECT_EQ(step.abort_code, code);
    EXPECT_FALSE(step.has_request());
    EXPECT_FALSE(client.busy());
    EXPECT_EQ(server.state(), SdoServerState::idle);
  }

  // For the hand-written server frames:
  void respond(const can::Frame& response, SdoClientOutcome outcome, const can::Frame& expected) {
    can::Frame out = sentinel_frame();
    const SdoClientStep step = client.on_response(response, out);
    EXPECT_EQ(step.outcome, outcome);
    EXPECT_TRUE(step.has_request());
    expect_frames_equal(out, expected);
  }
  void respond_silent(const can::Frame& response, SdoClientOutcome outcome) {
    can::Frame out = sentinel_frame();
    const SdoClientStep step = client.on_response(response, out);
    EXPECT_EQ(step.outcome, outcome);
    EXPECT_FALSE(step.has_request());
    expect_frame_is_sentinel(out);
  }
  // The client's abort: 80, index lo hi, sub, code little endian.
  void expect_client_abort(const can::Frame& response, std::initializer_list<std::uint8_t> abort,
                           std::uint32_t code) {
    can::Frame out = sentinel_frame();
    const SdoClientStep step = client.on_response(response, out);
    EXPECT_EQ(step.outcome, SdoClientOutcome::aborted_by_client);
    EXPECT_EQ(step.abort_code, code);
    EXPECT_TRUE(step.has_request());
    expect_frames_equal(out, request_of(abort));
    EXPECT_FALSE(client.busy());
  }
  void start_upload(SdoMultiplexer multiplexer) {
    can::Frame out{};
    ASSERT_EQ(client.start_upload(kNode, multiplexer, out), CodecStatus::ok);
  }
};

std::vector<std::uint8_t> pattern(std::size_t length) {
  std::vector<std::uint8_t> bytes(length);
  for (std::size_t i = 0; i < length; ++i) bytes[i] = static_cast<std::uint8_t>(0xA0U + 3U * i);
  return bytes;
}

// CiA 301: 1..4 bytes go in the initiate (one request); otherwise the initiate and one segment
// per 7 bytes, at least one (an empty value is one empty last segment).
int expected_requests(std::size_t length) {
  if (length >= 1 && length <= 4) return 1;
  return 1 + (length == 0 ? 1 : static_cast<int>((length + 6) / 7));
}

TEST_F(CanopenSdoClient, ExpeditedUpload_DeviceTypeAndIdentity_ValuesOfTheDictionary) {
  SdoClientStep step = upload({0x1000, 0});
  EXPECT_EQ(step.outcome, SdoClientOutcome::completed);
  EXPECT_EQ(step.multiplexer, (SdoMultiplexer{0x1000, 0}));
  ASSERT_EQ(client.value().size(), 4U);
  EXPECT_EQ(client.value()[0], 0x92);
  EXPECT_EQ(client.value()[3], 0x00);
  step = upload({0x1017, 0});
  EXPECT_EQ(step.outcome, SdoClientOutcome::completed);
  ASSERT_EQ(client.value().size(), 2U);
  EXPECT_EQ(client.value()[0], 0x64);
  step = upload({0x1018, 1});
  ASSERT_EQ(client.value().size(), 4U);
  EXPECT_EQ(client.value()[3], 0x12);
  EXPECT_EQ(requests_sent, 3);
  EXPECT_FALSE(client.busy());
}

TEST_F(CanopenSdoClient, Upload_ZeroToFortyBytes_TheStoredBytesInCiA301sFrameCount) {
  for (std::size_t length = 0; length <= storage.blob.size(); ++length) {
    const std::vector<std::uint8_t> value = pattern(length);
    std::copy(value.begin(), value.end(), storage.blob.begin());
    storage.blob_length = static_cast<std::uint32_t>(length);
    requests_sent = 0;
    const SdoClientStep step = upload({0x2000, 0});
    ASSERT_EQ(step.outcome, SdoClientOutcome::completed) << length << " bytes";
    ASSERT_EQ(client.value().size(), length);
    for (std::size_t i = 0; i < length; ++i) EXPECT_EQ(client.value()[i], value[i]) << i;
    EXPECT_EQ(requests_sent, expected_requests(length)) << length << " bytes";
    EXPECT_EQ(server.state(), SdoServerState::idle);
  }
}

TEST_F(CanopenSdoClient, Download_OneToFortyBytes_StoredInCiA301sFrameCount) {
  for (std::size_t length = 1; length <= storage.blob.size(); ++length) {
    const std::vector<std::uint8_t> value = pattern(length);
    storage.blob.fill(0);
    requests_sent = 0;
    const SdoClientStep step = download({0x2000, 0}, value);
    ASSERT_EQ(step.outcome, SdoClientOutcome::completed) << length << " bytes";
    ASSERT_EQ(storage.blob_length, length);
    for (std::size_t i = 0; i < length; ++i) EXPECT_EQ(storage.blob[i], value[i]) << i;
    EXPECT_EQ(requests_sent, expected_requests(length)) << length << " bytes";
    EXPECT_EQ(server.state(), SdoServerState::idle);
  }
}

TEST_F(CanopenSdoClient, ExpeditedDownload_HeartbeatTime_Written) {
  const std::array<std::uint8_t, 2> value{0xF4, 0x01};  // 500 ms
  EXPECT_EQ(download({0x1017, 0}, value).outcome, SdoClientOutcome::completed);
  EXPECT_EQ(storage.heartbeat[0], 0xF4);
  EXPECT_EQ(storage.heartbeat[1], 0x01);
  EXPECT_EQ(requests_sent, 1);
}

TEST_F(CanopenSdoClient, ServerAborts_EveryCodeTheServerSends_PassedOn) {
  const std::array<std::uint8_t, 1> one{1};
  const std::array<std::uint8_t, 4> four{1, 2, 3, 4};
  expect_server_abort(upload({0x3000, 0}), 0x06020000);  // object does not exist
  expect_server_abort(upload({0x1018, 5}), 0x06090011);  // sub-index does not exist
  expect_server_abort(upload({0x2001, 0}), 0x06010001);  // read of write-only
  expect_server_abort(download({0x1000, 0}, four), 0x06010002);  // write of a constant
  expect_server_abort(download({0x1017, 0}, four), 0x06070012);  // 4 bytes to a u16
  expect_server_abort(download({0x1017, 0}, one), 0x06070013);   // 1 byte to a u16
  const std::array<std::uint8_t, 2> too_high{0x65, 0x00};        // 101
  const std::array<std::uint8_t, 2> too_low{0x9B, 0xFF};         // -101
  expect_server_abort(download({0x2002, 0}, too_high), 0x06090031);
  expect_server_abort(download({0x2002, 0}, too_low), 0x06090032);
  const std::array<std::uint8_t, 1> seven{7};
  expect_server_abort(download({0x2003, 0}, seven), 0x06090030);  // refused by the device
  expect_server_abort(download({0x2004, 0}, one), 0x06010000);    // unsupported access
  expect_server_abort(upload({0x2005, 0}), 0x08000000);           // the dictionary is broken
  const std::vector<std::uint8_t> long_value = pattern(41);       // 41 bytes to 40
  can::Frame request{};
  SdoClient big{64};
  ASSERT_EQ(big.start_download(kNode, {0x2000, 0}, long_value, request), CodecStatus::ok);
  can::Frame response{};
  ASSERT_TRUE(server.on_request(request, response).has_response());
  const SdoClientStep step = big.on_response(response, request);
  EXPECT_EQ(step.outcome, SdoClientOutcome::aborted_by_server);
  EXPECT_EQ(step.abort_code, 0x06070012U);
  // The server times out a transfer the client left (0x05040000) and names it.
  storage.blob_length = 20;
  ASSERT_EQ(client.start_upload(kNode, {0x2000, 0}, request), CodecStatus::ok);
  ASSERT_EQ(server.on_request(request, response).outcome, SdoOutcome::responded);
  ASSERT_EQ(client.on_response(response, request).outcome, SdoClientOutcome::request);
  ASSERT_TRUE(server.on_timeout(response).has_response());
  expect_server_abort(client.on_response(response, request), 0x05040000);
}

TEST_F(CanopenSdoClient, ClientTimeoutAbort_EndsTheServersTransferToo) {
  storage.blob_length = 20;
  can::Frame request{};
  can::Frame response{};
  ASSERT_EQ(client.start_upload(kNode, {0x2000, 0}, request), CodecStatus::ok);
  ASSERT_EQ(server.on_request(request, response).outcome, SdoOutcome::responded);
  ASSERT_EQ(client.on_response(response, request).outcome, SdoClientOutcome::request);
  // The segment request is lost; the client's clock runs out.
  const SdoClientStep step = client.on_timeout(request);
  EXPECT_EQ(step.outcome, SdoClientOutcome::aborted_by_client);
  const SdoServerStep served = server.on_request(request, response);
  EXPECT_EQ(served.outcome, SdoOutcome::abort_received);
  EXPECT_EQ(served.abort_code, 0x05040000U);
  EXPECT_EQ(server.state(), SdoServerState::idle);
  // Both start afresh.
  EXPECT_EQ(upload({0x1000, 0}).outcome, SdoClientOutcome::completed);
}

// ---- Against hand-written server frames ---------------------------------------------------

TEST_F(CanopenSdoClient, StartUpload_Identity1_HandWorkedFrame) {
  // Initiate upload: ccs 2 -> 0x40; 0x1018 little endian 18 10; sub 1; bytes 4..7 reserved 0.
  can::Frame out = sentinel_frame();
  ASSERT_EQ(client.start_upload(NodeId{0x10}, {0x1018, 1}, out), CodecStatus::ok);
  expect_frames_equal(out, golden_frame(0x610, false, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}));
  EXPECT_TRUE(client.busy());
}

TEST_F(CanopenSdoClient, StartDownload_TwoBytes_ExpeditedWithSize) {
  // ccs 1 (0x20) | n = 4 - 2 = 2 in bits 3..2 (0x08) | e (0x02) | s (0x01) = 0x2B; 1000 = E8 03.
  const std::array<std::uint8_t, 2> value{0xE8, 0x03};
  can::Frame out = sentinel_frame();
  ASSERT_EQ(client.start_download(kNode, {0x1017, 0}, value, out), CodecStatus::ok);
  expect_frames_equal(out, request_of({0x2B, 0x17, 0x10, 0x00, 0xE8, 0x03, 0, 0}));
  // Acknowledgement: scs 3 -> 0x60 and the multiplexer.
  respond_silent(response_of({0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}), SdoClientOutcome::completed);
  EXPECT_FALSE(client.busy());
}

TEST_F(CanopenSdoClient, StartDownload_OneAndFourBytes_SetN) {
  // 1 byte: n = 3 -> 0x2F; 4 bytes: n = 0 -> 0x23.
  const std::array<std::uint8_t, 1> one{0x7F};
  can::Frame out{};
  ASSERT_EQ(client.start_download(kNode, {0x2001, 0}, one, out), CodecStatus::ok);
  expect_frames_equal(out, request_of({0x2F, 0x01, 0x20, 0x00, 0x7F, 0, 0, 0}));
  client.reset();
  const std::array<std::uint8_t, 4> four{1, 2, 3, 4};
  ASSERT_EQ(client.start_download(kNode, {0x2001, 2}, four, out), CodecStatus::ok);
  expect_frames_equal(out, request_of({0x23, 0x01, 0x20, 0x02, 1, 2, 3, 4}));
}

TEST_F(CanopenSdoClient, SegmentedDownload_TenBytes_HandWorkedFrames) {
  const std::array<std::uint8_t, 10> value{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  can::Frame out = sentinel_frame();
  // Initiate, segmented with size: 0x21, size 10 = 0A 00 00 00.
  ASSERT_EQ(client.start_download(kNode, {0x2000, 0}, value, out), CodecStatus::ok);
  expect_frames_equal(out, request_of({0x21, 0x00, 0x20, 0x00, 0x0A, 0, 0, 0}));
  // Ack -> segment 1: ccs 0, t = 0, n = 0, c = 0 -> 0x00, 7 bytes.
  respond(response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x00, 1, 2, 3, 4, 5, 6, 7}));
  // Ack t = 0 (scs 1 -> 0x20) -> segment 2: t = 1 (0x10), 3 bytes: n = 4 (0x08), c (0x01) = 0x19.
  respond(response_of({0x20, 0, 0, 0, 0, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x19, 8, 9, 10, 0, 0, 0, 0}));
  // Ack t = 1 (0x30): done.
  respond_silent(response_of({0x30, 0, 0, 0, 0, 0, 0, 0}), SdoClientOutcome::completed);
  EXPECT_FALSE(client.busy());
}

TEST_F(CanopenSdoClient, SegmentedUpload_TenBytes_HandWorkedFrames) {
  start_upload({0x1008, 0});
  // Initiate response: scs 2 (0x40) | s (0x01) = 0x41, size 10 -> request segment t = 0: 0x60.
  respond(response_of({0x41, 0x08, 0x10, 0x00, 0x0A, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x60, 0, 0, 0, 0, 0, 0, 0}));
  // Segment t = 0, 7 bytes (0x00) -> request t = 1: 0x70.
  respond(response_of({0x00, 'h', 'a', 'n', 'd', 'r', 'i', 'g'}), SdoClientOutcome::request,
          request_of({0x70, 0, 0, 0, 0, 0, 0, 0}));
  // Segment t = 1, 3 bytes, last: 0x10 | n = 4 (0x08) | c = 0x19.
  respond_silent(response_of({0x19, ' ', 'J', '0', 0, 0, 0, 0}), SdoClientOutcome::completed);
  const std::string text(client.value().begin(), client.value().end());
  EXPECT_EQ(text, "handrig J0");
}

TEST_F(CanopenSdoClient, ExpeditedUpload_SizeNotIndicated_FourBytes) {
  // 0x42: expedited without size: the 4 data bytes are the value.
  start_upload({0x1000, 0});
  respond_silent(response_of({0x42, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}),
                 SdoClientOutcome::completed);
  ASSERT_EQ(client.value().size(), 4U);
  EXPECT_EQ(client.value()[1], 0x01);
}

TEST_F(CanopenSdoClient, WrongToggleFromServer_Upload_ClientAborts05030000) {
  start_upload({0x1008, 0});
  respond(response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x60, 0, 0, 0, 0, 0, 0, 0}));
  // The first segment must carry t = 0; 0x10 carries 1. Abort 0x05030000: 00 00 03 05.
  expect_client_abort(response_of({0x10, 1, 2, 3, 4, 5, 6, 7}),
                      {0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05}, 0x05030000);
}

TEST_F(CanopenSdoClient, WrongToggleFromServer_DownloadAck_ClientAborts05030000) {
  const std::array<std::uint8_t, 10> value{};
  can::Frame out{};
  ASSERT_EQ(client.start_download(kNode, {0x2000, 0}, value, out), CodecStatus::ok);
  respond(response_of({0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x00, 0, 0, 0, 0, 0, 0, 0}));
  // The segment went with t = 0; an acknowledgement with t = 1 (0x30) does not match it.
  expect_client_abort(response_of({0x30, 0, 0, 0, 0, 0, 0, 0}),
                      {0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x03, 0x05}, 0x05030000);
}

TEST_F(CanopenSdoClient, WrongMultiplexer_ClientAborts05040001) {
  // Asked for 0x1008:0, answered for 0x1009:0. Abort 0x05040001: 01 00 04 05.
  start_upload({0x1008, 0});
  expect_client_abort(response_of({0x4F, 0x09, 0x10, 0x00, 0x01, 0, 0, 0}),
                      {0x80, 0x08, 0x10, 0x00, 0x01, 0x00, 0x04, 0x05}, 0x05040001);
  // The same for a download acknowledgement naming sub-index 1.
  const std::array<std::uint8_t, 1> one{1};
  can::Frame out{};
  ASSERT_EQ(client.start_download(kNode, {0x2001, 0}, one, out), CodecStatus::ok);
  expect_client_abort(response_of({0x60, 0x01, 0x20, 0x01, 0, 0, 0, 0}),
                      {0x80, 0x01, 0x20, 0x00, 0x01, 0x00, 0x04, 0x05}, 0x05040001);
}

TEST_F(CanopenSdoClient, WrongCommand_ClientAborts05040001) {
  // An upload answered by a download acknowledgement (0x60).
  start_upload({0x1000, 0});
  expect_client_abort(response_of({0x60, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
                      {0x80, 0x00, 0x10, 0x00, 0x01, 0x00, 0x04, 0x05}, 0x05040001);
  // A block response (scs 6: 0xC0) nobody asked for: the codec says value_out_of_range.
  start_upload({0x1000, 0});
  can::Frame out{};
  const SdoClientStep step =
      client.on_response(response_of({0xC4, 0x00, 0x10, 0x00, 0x7F, 0, 0, 0}), out);
  EXPECT_EQ(step.outcome, SdoClientOutcome::aborted_by_client);
  EXPECT_EQ(step.status, CodecStatus::value_out_of_range);
  EXPECT_EQ(step.abort_code, 0x05040001U);
  // An initiate upload response in the middle of the segments.
  start_upload({0x1008, 0});
  respond(response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x60, 0, 0, 0, 0, 0, 0, 0}));
  expect_client_abort(response_of({0x41, 0x08, 0x10, 0x00, 0x14, 0, 0, 0}),
                      {0x80, 0x08, 0x10, 0x00, 0x01, 0x00, 0x04, 0x05}, 0x05040001);
}

TEST_F(CanopenSdoClient, UploadLongerThanTheBuffer_ClientAborts06070012) {
  // The client holds 64 bytes. Size 65 indicated: refused at once (65 = 41 00 00 00).
  start_upload({0x2000, 0});
  expect_client_abort(response_of({0x41, 0x00, 0x20, 0x00, 0x41, 0, 0, 0}),
                      {0x80, 0x00, 0x20, 0x00, 0x12, 0x00, 0x07, 0x06}, 0x06070012);
  // Size not indicated (0x40): refused at the segment that passes 64 bytes, the 10th (70).
  start_upload({0x2000, 0});
  respond(response_of({0x40, 0x00, 0x20, 0x00, 0, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x60, 0, 0, 0, 0, 0, 0, 0}));
  for (std::uint8_t s = 0; s < 9; ++s) {
    const auto t = static_cast<std::uint8_t>((s % 2) << 4U);
    respond(response_of({t, 1, 2, 3, 4, 5, 6, 7}), SdoClientOutcome::request,
            request_of({static_cast<std::uint8_t>(0x60U | (t ^ 0x10U)), 0, 0, 0, 0, 0, 0, 0}));
  }
  expect_client_abort(response_of({0x10, 1, 2, 3, 4, 5, 6, 7}),
                      {0x80, 0x00, 0x20, 0x00, 0x12, 0x00, 0x07, 0x06}, 0x06070012);
  // An expedited 4-byte value for a 2-byte client.
  SdoClient small{2};
  can::Frame out{};
  ASSERT_EQ(small.start_upload(kNode, {0x1000, 0}, out), CodecStatus::ok);
  const SdoClientStep step =
      small.on_response(response_of({0x43, 0x00, 0x10, 0x00, 1, 2, 3, 4}), out);
  EXPECT_EQ(step.outcome, SdoClientOutcome::aborted_by_client);
  EXPECT_EQ(step.abort_code, 0x06070012U);
}

TEST_F(CanopenSdoClient, SegmentsDisagreeWithTheIndicatedSize_ClientAborts06070010) {
  // Size 10 indicated, the first segment (7 bytes) says it is the last (0x01).
  start_upload({0x1008, 0});
  respond(response_of({0x41, 0x08, 0x10, 0x00, 0x0A, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x60, 0, 0, 0, 0, 0, 0, 0}));
  expect_client_abort(response_of({0x01, 1, 2, 3, 4, 5, 6, 7}),
                      {0x80, 0x08, 0x10, 0x00, 0x10, 0x00, 0x07, 0x06}, 0x06070010);
  // Size 5 indicated, a first segment of 7 bytes.
  start_upload({0x1008, 0});
  respond(response_of({0x41, 0x08, 0x10, 0x00, 0x05, 0, 0, 0}), SdoClientOutcome::request,
          request_of({0x60, 0, 0, 0, 0, 0, 0, 0}));
  expect_client_abort(response_of({0x00, 1, 2, 3, 4, 5, 6, 7}),
                      {0x80, 0x08, 0x10, 0x00, 0x10, 0x00, 0x07, 0x06}, 0x06070010);
}

TEST_F(CanopenSdoClient, Timeout_ClientAborts05040000_IdleIgnored) {
  can::Frame out = sentinel_frame();
  EXPECT_EQ(client.on_timeout(out).outcome, SdoClientOutcome::ignored);
  expect_frame_is_sentinel(out);
  start_upload({0x1018, 4});
  const SdoClientStep step = client.on_timeout(out);
  EXPECT_EQ(step.outcome, SdoClientOutcome::aborted_by_client);
  EXPECT_EQ(step.abort_code, 0x05040000U);
  // 80 18 10 04, 0x05040000 = 00 00 04 05.
  expect_frames_equal(out, request_of({0x80, 0x18, 0x10, 0x04, 0x00, 0x00, 0x04, 0x05}));
  EXPECT_FALSE(client.busy());
}

TEST_F(CanopenSdoClient, ServerAbort_AnyCode_PassedOnWithItsCode) {
  // The 15 codes of CiA 301 written out (sdo.hpp's list), each in a hand-built abort frame.
  const std::array<std::uint32_t, 15> codes{0x05030000, 0x05040000, 0x05040001, 0x06010000,
                                            0x06010001, 0x06010002, 0x06020000, 0x06070010,
                                            0x06070012, 0x06070013, 0x06090011, 0x06090030,
                                            0x06090031, 0x06090032, 0x08000000};
  for (const std::uint32_t code : codes) {
    start_upload({0x1018, 1});
    can::Frame abort = response_of({0x80, 0x18, 0x10, 0x01, 0, 0, 0, 0});
    for (std::size_t i = 0; i < 4; ++i) abort.data[4 + i] = static_cast<std::uint8_t>(code >> (8U * i));
    can::Frame out = sentinel_frame();
    const SdoClientStep step = client.on_response(abort, out);
    EXPECT_EQ(step.outcome, SdoClientOutcome::aborted_by_server) << std::hex << code;
    EXPECT_EQ(step.abort_code, code);
    EXPECT_EQ(step.multiplexer, (SdoMultiplexer{0x1018, 1}));
    expect_frame_is_sentinel(out);
    EXPECT_FALSE(client.busy());
  }
  // A server that lost the transfer names 0:0: the abort still ends it.
  start_upload({0x1008, 0});
  respond_silent(response_of({0x80, 0, 0, 0, 0x01, 0x00, 0x04, 0x05}),
                 SdoClientOutcome::aborted_by_server);
}

TEST_F(CanopenSdoClient, ForeignAndMalformedFrames_Ignored_TransferContinues) {
  start_upload({0x1000, 0});
  respond_silent(golden_frame(0x586, false, {0x43, 0x00, 0x10, 0x00, 1, 2, 3, 4}),
                 SdoClientOutcome::ignored);                                        // node 6
  respond_silent(golden_frame(0x705, false, {0x7F}), SdoClientOutcome::ignored);   // heartbeat
  respond_silent(golden_frame(kRequestId, false, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
                 SdoClientOutcome::ignored);                                        // a request
  respond_silent(golden_frame(kResponseId, false, {0x43, 0x00, 0x10, 0x00, 1, 2, 3}),
                 SdoClientOutcome::ignored);                                        // 7 bytes
  respond_silent(golden_frame(kResponseId, true, {0x43, 0x00, 0x10, 0x00, 1, 2, 3, 4}),
                 SdoClientOutcome::ignored);                                        // FD
  EXPECT_TRUE(client.busy());
  respond_silent(response_of({0x43, 0x00, 0x10, 0x00, 1, 2, 3, 4}), SdoClientOutcome::completed);
  // Idle: a response, even an abort, is ignored.
  respond_silent(response_of({0x80, 0x00, 0x10, 0x00, 0, 0, 0x02, 0x06}), SdoClientOutcome::ignored);
  ASSERT_EQ(client.value().size(), 4U);  // the value stays until the next start
}

TEST_F(CanopenSdoClient, StartRefused_BusyInvalidNodeOrValueSize_RequestUntouched) {
  const std::array<std::uint8_t, 2> value{1, 2};
  const std::array<std::uint8_t, 65> too_long{};
  can::Frame out = sentinel_frame();
  EXPECT_EQ(client.start_upload(NodeId{0}, {0x1000, 0}, out), CodecStatus::value_out_of_range);
  EXPECT_EQ(client.start_upload(NodeId{128}, {0x1000, 0}, out), CodecStatus::value_out_of_range);
  EXPECT_EQ(client.start_download(kNode, {0x2000, 0}, std::span<const std::uint8_t>{}, out),
            CodecStatus::value_out_of_range);
  EXPECT_EQ(client.start_download(kNode, {0x2000, 0}, too_long, out),
            CodecStatus::value_out_of_range);
  expect_frame_is_sentinel(out);
  EXPECT_FALSE(client.busy());
  can::Frame first{};
  ASSERT_EQ(client.start_upload(kNode, {0x1000, 0}, first), CodecStatus::ok);
  EXPECT_EQ(client.start_upload(kNode, {0x1017, 0}, out), CodecStatus::value_out_of_range);
  EXPECT_EQ(client.start_download(kNode, {0x1017, 0}, value, out), CodecStatus::value_out_of_range);
  expect_frame_is_sentinel(out);
  client.reset();
  EXPECT_FALSE(client.busy());
  EXPECT_EQ(client.start_download(kNode, {0x1017, 0}, value, out), CodecStatus::ok);
}

TEST_F(CanopenSdoClient, ZeroBuffer_Throws) {
  EXPECT_THROW(SdoClient{0}, std::invalid_argument);
  EXPECT_EQ(SdoClient{7}.max_value_size(), 7U);
}

}  // namespace
}  // namespace handrig::canopen
