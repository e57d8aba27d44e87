// The SDO server allocates nothing after construction: every heap allocation (malloc, and so
// operator new) is counted while it serves expedited and segmented transfers both ways, aborts
// of every kind, a timeout and foreign frames. Its transfer buffer is sized in the
// constructor, outside the count. The counter is handrig::malloc_counter.
#include <gtest/gtest.h>

#include <array>

#include "handrig/canopen/sdo_server.hpp"
#include "handrig/testing/malloc_counter.hpp"

namespace handrig::canopen {
namespace {

can::Frame request(std::initializer_list<std::uint8_t> bytes) {
  can::Frame frame{};
  frame.id = 0x605;
  frame.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t byte : bytes) frame.data[i++] = byte;
  return frame;
}

TEST(CanopenSdoServerAllocation, TransfersAbortsAndTimeouts_AllocateNothing) {
  std::array<std::uint8_t, 4> device_type{0x92, 0x01, 0x02, 0x00};
  std::array<std::uint8_t, 2> heartbeat{0x64, 0x00};
  std::array<std::uint8_t, 64> blob{};
  std::uint32_t blob_length{20};
  const std::array<BufferEntry, 3> table{{
      {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, device_type},
      {{0x1017, 0}, {SdoDataType::unsigned16, SdoAccess::read_write, 0, 0, 1000}, heartbeat},
      {{0x2000, 0}, {SdoDataType::domain, SdoAccess::read_write, 64}, blob, &blob_length},
  }};
  BufferObjectDictionary dictionary{table};
  SdoServer server{NodeId{5}, dictionary};
  const std::array<can::Frame, 22> script{{
      request({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}),      // expedited upload
      request({0x2B, 0x17, 0x10, 0x00, 0xC8, 0, 0, 0}),   // expedited download
      request({0x2B, 0x17, 0x10, 0x00, 0xE9, 0x03, 0, 0}),// 1001: value too high
      request({0x40, 0x00, 0x20, 0x00, 0, 0, 0, 0}),      // segmented upload of 20 bytes
      request({0x60, 0, 0, 0, 0, 0, 0, 0}),
      request({0x70, 0, 0, 0, 0, 0, 0, 0}),
      request({0x60, 0, 0, 0, 0, 0, 0, 0}),
      request({0x21, 0x00, 0x20, 0x00, 0x0E, 0, 0, 0}),   // segmented download of 14 bytes
      request({0x00, 1, 2, 3, 4, 5, 6, 7}),
      request({0x11, 8, 9, 10, 11, 12, 13, 14}),
      request({0x40, 0x00, 0x20, 0x00, 0, 0, 0, 0}),      // upload, then a toggle error
      request({0x70, 0, 0, 0, 0, 0, 0, 0}),
      request({0x40, 0x00, 0x30, 0x00, 0, 0, 0, 0}),      // object does not exist
      request({0x40, 0x00, 0x10, 0x01, 0, 0, 0, 0}),      // sub-index does not exist
      request({0x23, 0x00, 0x10, 0x00, 1, 2, 3, 4}),      // write of a constant
      request({0xE0, 0, 0, 0, 0, 0, 0, 0}),               // ccs 7
      request({0xC2, 0x00, 0x20, 0x00, 0, 0, 0, 0}),      // block download
      request({0x60, 0, 0, 0}),                           // malformed: ignored
      request({0x21, 0x00, 0x20, 0x00, 0x0E, 0, 0, 0}),   // download, then the client aborts
      request({0x80, 0x00, 0x20, 0x00, 0, 0, 0x04, 0x05}),
      request({0x40, 0x00, 0x20, 0x00, 0, 0, 0, 0}),      // upload, left to time out
      request({0x60, 0, 0, 0, 0, 0, 0, 0}),
  }};
  int responses = 0;
  handrig::testing::start_counting_allocations();
  for (int round = 0; round < 100; ++round) {
    for (const can::Frame& frame : script) {
      can::Frame response{};
      if (server.on_request(frame, response).has_response()) ++responses;
    }
    can::Frame response{};
    if (server.on_timeout(response).has_response()) ++responses;
  }
  const long allocations = handrig::testing::stop_counting_allocations();
  EXPECT_EQ(allocations, 0);
  // Every frame but the malformed one and the client's abort is answered, and the timeout.
  EXPECT_EQ(responses, 100 * 21);
  EXPECT_EQ(server.state(), SdoServerState::idle);
}

}  // namespace
}  // namespace handrig::canopen
