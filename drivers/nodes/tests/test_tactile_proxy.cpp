// The tactile proxy: a scan's stamp is the SYNC it was read at (frame 4 echoes it), fresh only in
// the cycle frame 4 is due (4 after that SYNC). Frames built byte by byte from docs/handrig.dbc
// (Tactile_T0, 0x1B0: frames 0..3 64 bytes, frame 4 16 bytes), not by the encoder.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>

#include "dbc_frames.hpp"
#include "handrig/nodes/tactile_proxy.hpp"

namespace handrig::nodes::testing {
namespace {

using namespace std::chrono_literals;

can::Frame scan_frame(std::uint8_t index, std::uint8_t scan_counter, std::uint8_t taxel,
                      std::uint8_t sync_counter = 0) {
  return tactile_scan_frame(index, scan_counter, taxel, sync_counter);
}

class TactileProxySync : public ::testing::Test {
 protected:
  void sync(std::uint8_t counter) {
    now += 1ms;
    proxy.begin_cycle(counter, now);
  }
  void receive(const can::Frame& frame) { ASSERT_TRUE(proxy.handle(frame, now)); }
  /// SYNCs first..first+3, each answered by one of frames 0..3 of the scan; frame 4 is the caller's.
  void first_four_frames(std::uint8_t first, std::uint8_t scan_counter, std::uint8_t taxel) {
    for (std::uint8_t i = 0; i < 4; ++i) {
      sync(static_cast<std::uint8_t>(first + i));
      receive(scan_frame(i, scan_counter, taxel));
    }
  }
  [[nodiscard]] const TactileReading& reading() const { return proxy.reading(); }

  TactileProxy proxy{{.node = canopen::NodeId{0x30}}};
  std::chrono::microseconds now{5s};
};

TEST_F(TactileProxySync, FrameFourInItsCycle_FreshStampedWithTheScanSync) {
  first_four_frames(11, 3, 0x42);
  sync(15);
  receive(scan_frame(4, 3, 0x42, 11));
  EXPECT_EQ(proxy.scans_completed(), 1U);
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 11);
  EXPECT_EQ(reading().scan.sync_counter, 11);
  EXPECT_EQ(reading().scan.scan_counter, 3);
  EXPECT_EQ(reading().scan.taxels[0], 0x42);
  EXPECT_EQ(reading().scan.taxels[255], 0x42);
  EXPECT_EQ(proxy.sync_age_cycles(reading().stamp.sync_counter), 4U);
  EXPECT_EQ(proxy.counters().late_frames, 0U);
  // It stays the newest scan, not fresh, growing older: 5 cycles at the next SYNC.
  sync(16);
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(proxy.sync_age_cycles(reading().stamp.sync_counter), 5U);
}

TEST_F(TactileProxySync, FrameFourOneCycleLate_KeptNotFreshCountedLate) {
  first_four_frames(11, 3, 0x42);
  sync(15);  // frame 4 due, not there
  sync(16);
  receive(scan_frame(4, 3, 0x42, 11));
  EXPECT_EQ(proxy.scans_completed(), 1U);
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 11);
  EXPECT_EQ(reading().scan.taxels[100], 0x42);
  EXPECT_EQ(proxy.counters().late_frames, 1U);
}

TEST_F(TactileProxySync, LateScanOlderThanTheReading_NotTaken) {
  first_four_frames(11, 3, 0x42);
  sync(15);
  receive(scan_frame(4, 3, 0x42, 11));
  // Scan 2 (read at SYNC 1, long ago) completes now from reordered frames: late and older.
  sync(16);
  for (std::uint8_t i = 0; i < 4; ++i) receive(scan_frame(i, 2, 0x11));
  receive(scan_frame(4, 2, 0x11, 1));
  EXPECT_EQ(proxy.scans_completed(), 2U);
  EXPECT_EQ(reading().scan.scan_counter, 3);
  EXPECT_EQ(reading().scan.taxels[0], 0x42);
  EXPECT_EQ(reading().stamp.sync_counter, 11);
  EXPECT_EQ(proxy.counters().late_frames, 1U);
}

TEST_F(TactileProxySync, SyncWithoutCounter_CompletionCycleIsAllThereIs) {
  for (std::uint8_t i = 0; i < 4; ++i) {
    sync(0);
    receive(scan_frame(i, 0, 0x07));
  }
  sync(0);
  receive(scan_frame(4, 0, 0x07, 0));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 0);
  EXPECT_EQ(proxy.counters().late_frames, 0U);
}

}  // namespace
}  // namespace handrig::nodes::testing
