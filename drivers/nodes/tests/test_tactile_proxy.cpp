// The tactile proxy: a scan's stamp is the SYNC it was read at (frame 4 echoes it), fresh only in
// the cycle frame 4 is due (4 after that SYNC). Frames built byte by byte from docs/handrig.dbc
// (Tactile_T0, 0x1B0: frames 0..3 64 bytes, frame 4 16 bytes), not by the encoder.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>

#include "handrig/nodes/tactile_proxy.hpp"

namespace handrig::nodes::testing {
namespace {

using namespace std::chrono_literals;

/// Frame `index` of scan `scan_counter`: FrameIndex 0|8, ScanCounter 8|8, every taxel of the
/// frame = `taxel`; frame 4 also Status 80|16 = 0 and SyncCounter 96|8 = `sync_counter`.
can::Frame scan_frame(std::uint8_t index, std::uint8_t scan_counter, std::uint8_t taxel,
                      std::uint8_t sync_counter = 0) {
  can::Frame f{};
  f.id = 0x1B0;
  f.fd = true;
  f.bitrate_switch = true;
  f.len = index < 4 ? 64 : 16;
  f.data[0] = index;
  f.data[1] = scan_counter;
  const std::size_t taxels = index < 4 ? 62 : 8;
  for (std::size_t k = 0; k < taxels; ++k) f.data[2 + k] = taxel;
  if (index == 4) f.data[12] = sync_counter;
  return f;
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
