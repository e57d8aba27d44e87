// The blocking SDO requester over a scripted channel that plays a real SdoServer: whole
// transfers, the server's aborts and describe()'s text, the timeout and the abort it sends,
// frames that are not the response reaching the observer, and the channel's failures.
#include "handrig/nodes/sdo_requester.hpp"

#include <gtest/gtest.h>

#include <array>
#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

#include "handrig/canopen/sdo_server.hpp"

namespace handrig::nodes {
namespace {

using namespace std::chrono_literals;
using canopen::NodeId;
using canopen::SdoMultiplexer;

constexpr NodeId kNode{0x10};

can::Frame frame_of(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  can::Frame frame{};
  frame.id = id;
  for (const std::uint8_t byte : bytes) frame.data[frame.len++] = byte;
  return frame;
}

// A channel whose other end is an SDO server: every frame sent is handed to it and its answer
// queued, behind any frames the test queued first. `silent` drops the answers.
class ServerChannel final : public can::Channel {
 public:
  explicit ServerChannel(canopen::SdoServer& server) : server_{&server} {}
  std::vector<can::Frame> sent{};
  std::deque<can::Received> pending{};
  bool silent{false};
  std::error_code send_error{};

  std::error_code send(const can::Frame& frame) noexcept override {
    if (send_error) return send_error;
    sent.push_back(frame);
    can::Frame response{};
    if (!silent && server_->on_request(frame, response).has_response()) {
      can::Received received{};
      received.frame = response;
      pending.push_back(received);
    }
    return {};
  }
  std::error_code receive(can::Received& out, std::chrono::nanoseconds) noexcept override {
    if (pending.empty()) return std::make_error_code(std::errc::timed_out);
    out = pending.front();
    pending.pop_front();
    return {};
  }
  const can::ChannelCounters& counters() const noexcept override { return counters_; }
  std::string_view name() const noexcept override { return "scripted"; }

 private:
  canopen::SdoServer* server_{nullptr};
  can::ChannelCounters counters_{};
};

struct Device {
  std::array<std::uint8_t, 4> device_type{0x92, 0x01, 0x02, 0x00};
  std::array<std::uint8_t, 2> heartbeat{0x64, 0x00};
  std::array<std::uint8_t, 24> name{'h', 'a', 'n', 'd', 'r', 'i', 'g', ' ', 'j', 'o', 'i', 'n',
                                    't', ' ', 'c', 't', 'r', 'l', ' ', '0'};
  std::uint32_t name_length{20};
  std::array<canopen::BufferEntry, 3> table{{
      {{0x1000, 0}, {canopen::SdoDataType::unsigned32, canopen::SdoAccess::constant}, device_type},
      {{0x1017, 0}, {canopen::SdoDataType::unsigned16, canopen::SdoAccess::read_write}, heartbeat},
      {{0x1008, 0}, {canopen::SdoDataType::visible_string, canopen::SdoAccess::read_write, 24}, name,
       &name_length},
  }};
};

class NodesSdoRequester : public ::testing::Test {
 protected:
  Device device{};
  canopen::BufferObjectDictionary dictionary{device.table};
  canopen::SdoServer server{kNode, dictionary};
  ServerChannel channel{server};
  SdoRequester requester{channel, 100ms, 64};
};

TEST_F(NodesSdoRequester, Upload_ExpeditedAndSegmented_Values) {
  std::array<std::uint8_t, 64> out{};
  SdoResult result = requester.upload(kNode, {0x1000, 0}, out);
  ASSERT_TRUE(result.ok()) << result.describe();
  EXPECT_EQ(result.length, 4U);
  EXPECT_EQ(out[0], 0x92);
  EXPECT_EQ(result.describe(), "ok");
  result = requester.upload(kNode, {0x1008, 0}, out);
  ASSERT_TRUE(result.ok()) << result.describe();
  EXPECT_EQ(std::string(out.begin(), out.begin() + result.length), "handrig joint ctrl 0");
  // Initiate + 3 segment requests (20 bytes: 7 + 7 + 6), after the first upload's one.
  EXPECT_EQ(channel.sent.size(), 5U);
}

TEST_F(NodesSdoRequester, Download_ExpeditedAndSegmented_Stored) {
  const std::array<std::uint8_t, 2> period{0xF4, 0x01};
  SdoResult result = requester.download(kNode, {0x1017, 0}, period);
  ASSERT_TRUE(result.ok()) << result.describe();
  EXPECT_EQ(result.length, 2U);
  EXPECT_EQ(device.heartbeat[0], 0xF4);
  const std::string text = "finger 2 joints";
  result = requester.download(
      kNode, {0x1008, 0},
      std::span<const std::uint8_t>{reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
  ASSERT_TRUE(result.ok()) << result.describe();
  EXPECT_EQ(device.name_length, text.size());
  EXPECT_EQ(std::string(device.name.begin(), device.name.begin() + device.name_length), text);
}

TEST_F(NodesSdoRequester, ServerAbort_CodeAndCiA301Text) {
  std::array<std::uint8_t, 8> out{};
  const SdoResult result = requester.upload(kNode, {0x1018, 0}, out);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.abort_code, 0x06020000U);
  EXPECT_FALSE(result.client_abort);
  EXPECT_EQ(result.describe(), "SDO abort 0x06020000 (object does not exist in the object dictionary)");
}

TEST_F(NodesSdoRequester, Timeout_SendsTheAbort_AndSaysSo) {
  channel.silent = true;
  std::array<std::uint8_t, 8> out{};
  const SdoResult result = requester.upload(kNode, {0x1000, 0}, out);
  EXPECT_TRUE(result.timed_out);
  EXPECT_EQ(result.abort_code, 0U);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.describe(), "no SDO response in time (timeout)");
  // The initiate, then the abort 0x05040000: 80 00 10 00 00 00 04 05.
  ASSERT_EQ(channel.sent.size(), 2U);
  const can::Frame expected = frame_of(0x610, {0x80, 0x00, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05});
  EXPECT_EQ(channel.sent[1].id, expected.id);
  EXPECT_EQ(channel.sent[1].data, expected.data);
  // The next transfer starts afresh.
  channel.silent = false;
  EXPECT_TRUE(requester.upload(kNode, {0x1000, 0}, out).ok());
}

TEST_F(NodesSdoRequester, FramesThatAreNotTheResponse_GoToTheObserver) {
  std::vector<std::uint32_t> seen;
  requester.set_frame_observer([&seen](const can::Received& received) { seen.push_back(received.frame.id); });
  can::Received boot_up{};
  boot_up.frame = frame_of(0x711, {0x00});  // another node's boot-up message
  can::Received other{};
  other.frame = frame_of(0x591, {0x43, 0x00, 0x10, 0x00, 1, 2, 3, 4});  // another server's SDO
  channel.pending.push_back(boot_up);
  channel.pending.push_back(other);
  std::array<std::uint8_t, 8> out{};
  ASSERT_TRUE(requester.upload(kNode, {0x1000, 0}, out).ok());
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{0x711, 0x591}));
  EXPECT_EQ(out[0], 0x92);
}

TEST_F(NodesSdoRequester, ValueLongerThanOut_ClientAbort06070012_NothingCopied) {
  std::array<std::uint8_t, 8> out{};
  const SdoResult result = requester.upload(kNode, {0x1008, 0}, out);
  EXPECT_EQ(result.abort_code, 0x06070012U);
  EXPECT_TRUE(result.client_abort);
  EXPECT_EQ(result.length, 20U);
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(result.describe(),
            "SDO abort 0x06070012 (data type does not match, length of service parameter too high)"
            " sent by the client");
}

TEST_F(NodesSdoRequester, ChannelSendFails_ChannelError) {
  channel.send_error = std::make_error_code(std::errc::no_buffer_space);
  std::array<std::uint8_t, 8> out{};
  SdoResult result = requester.upload(kNode, {0x1000, 0}, out);
  EXPECT_EQ(result.channel_error, std::errc::no_buffer_space);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.describe().rfind("CAN channel error: ", 0), 0U);
  channel.send_error = {};
  result = requester.upload(kNode, {0x1000, 0}, out);  // the client was reset
  EXPECT_TRUE(result.ok()) << result.describe();
}

TEST_F(NodesSdoRequester, BadArguments_Throw) {
  std::array<std::uint8_t, 8> out{};
  EXPECT_THROW((void)requester.upload(NodeId{0}, {0x1000, 0}, out), std::invalid_argument);
  EXPECT_THROW((void)requester.download(kNode, {0x1000, 0}, std::span<const std::uint8_t>{}),
               std::invalid_argument);
  const std::array<std::uint8_t, 65> too_long{};
  EXPECT_THROW((void)requester.download(kNode, {0x1008, 0}, too_long), std::invalid_argument);
  EXPECT_THROW(SdoRequester(channel, 0ms, 8), std::invalid_argument);
  EXPECT_THROW(SdoRequester(channel, 1ms, 0), std::invalid_argument);
}

}  // namespace
}  // namespace handrig::nodes
