// The SDO client allocates nothing after construction: every heap allocation (malloc, and so
// operator new) is counted while it runs expedited and segmented transfers both ways against
// the real server, is aborted by the server, aborts itself (wrong toggle, timeout) and is handed
// foreign frames. Its transfer buffer is sized in the constructor, outside the count. The
// counter is handrig::malloc_counter.
#include <gtest/gtest.h>

#include <array>

#include "handrig/canopen/sdo_client.hpp"
#include "handrig/canopen/sdo_server.hpp"
#include "handrig/testing/malloc_counter.hpp"

namespace handrig::canopen {
namespace {

constexpr NodeId kNode{5};

can::Frame frame_of(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  can::Frame frame{};
  frame.id = id;
  frame.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t byte : bytes) frame.data[i++] = byte;
  return frame;
}

// Runs one transfer between client and server; returns the client's last outcome.
SdoClientOutcome run(SdoClient& client, SdoServer& server, can::Frame request) {
  for (int guard = 0; guard < 20; ++guard) {
    can::Frame response{};
    if (!server.on_request(request, response).has_response()) return SdoClientOutcome::ignored;
    const SdoClientStep step = client.on_response(response, request);
    if (step.outcome != SdoClientOutcome::request) return step.outcome;
  }
  return SdoClientOutcome::ignored;
}

TEST(CanopenSdoClientAllocation, TransfersAbortsAndTimeouts_AllocateNothing) {
  std::array<std::uint8_t, 4> device_type{0x92, 0x01, 0x02, 0x00};
  std::array<std::uint8_t, 2> heartbeat{0x64, 0x00};
  std::array<std::uint8_t, 64> blob{};
  std::uint32_t blob_length{20};
  const std::array<BufferEntry, 3> table{{
      {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, device_type},
      {{0x1017, 0}, {SdoDataType::unsigned16, SdoAccess::read_write}, heartbeat},
      {{0x2000, 0}, {SdoDataType::domain, SdoAccess::read_write, 64}, blob, &blob_length},
  }};
  BufferObjectDictionary dictionary{table};
  SdoServer server{kNode, dictionary};
  SdoClient client{64};
  const std::array<std::uint8_t, 2> short_value{0xC8, 0x00};
  std::array<std::uint8_t, 30> long_value{};
  for (std::size_t i = 0; i < long_value.size(); ++i) long_value[i] = static_cast<std::uint8_t>(i);
  int completed = 0;
  int aborted = 0;
  handrig::testing::start_counting_allocations();
  for (int round = 0; round < 100; ++round) {
    can::Frame request{};
    if (client.start_upload(kNode, {0x1000, 0}, request) == CodecStatus::ok &&
        run(client, server, request) == SdoClientOutcome::completed) {
      ++completed;
    }
    if (client.start_upload(kNode, {0x2000, 0}, request) == CodecStatus::ok &&
        run(client, server, request) == SdoClientOutcome::completed) {
      ++completed;
    }
    if (client.start_download(kNode, {0x1017, 0}, short_value, request) == CodecStatus::ok &&
        run(client, server, request) == SdoClientOutcome::completed) {
      ++completed;
    }
    if (client.start_download(kNode, {0x2000, 0}, long_value, request) == CodecStatus::ok &&
        run(client, server, request) == SdoClientOutcome::completed) {
      ++completed;
    }
    // The server aborts: object does not exist.
    if (client.start_upload(kNode, {0x3000, 0}, request) == CodecStatus::ok &&
        run(client, server, request) == SdoClientOutcome::aborted_by_server) {
      ++aborted;
    }
    // The client aborts: a wrong toggle, then a timeout; foreign frames in between.
    if (client.start_upload(kNode, {0x2000, 0}, request) == CodecStatus::ok) {
      (void)client.on_response(frame_of(0x705, {0x7F}), request);
      (void)client.on_response(frame_of(0x585, {0x41, 0x00, 0x20, 0x00, 0x1E, 0, 0, 0}), request);
      if (client.on_response(frame_of(0x585, {0x10, 1, 2, 3, 4, 5, 6, 7}), request).outcome ==
          SdoClientOutcome::aborted_by_client) {
        ++aborted;
      }
    }
    if (client.start_upload(kNode, {0x1017, 0}, request) == CodecStatus::ok &&
        client.on_timeout(request).outcome == SdoClientOutcome::aborted_by_client) {
      ++aborted;
    }
    (void)server.on_request(request, request);  // the server takes the client's abort
  }
  const long allocations = handrig::testing::stop_counting_allocations();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(completed, 100 * 4);
  EXPECT_EQ(aborted, 100 * 3);
  EXPECT_FALSE(client.busy());
}

}  // namespace
}  // namespace handrig::canopen
