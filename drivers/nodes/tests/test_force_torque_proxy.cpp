// The force/torque proxy's use of the SYNC counter echo (FtSample byte 16) beside its sample
// counter, fed frames built byte by byte from docs/handrig.dbc (FtSample_F0, 0x1A0, 20 bytes),
// not by the encoder.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>

#include "handrig/nodes/force_torque_proxy.hpp"

namespace handrig::nodes::testing {
namespace {

using namespace std::chrono_literals;

/// FtSample_F0: Fz 32|16 = `fz_mn` (1 mN per count), SampleCounter 96|16 = `sample_counter`,
/// SyncCounter 128|8 = `sync_counter`; other signals and the reserved bytes 17..19 zero.
can::Frame sample(std::uint16_t sample_counter, std::uint8_t sync_counter, std::int16_t fz_mn = 0) {
  can::Frame f{};
  f.id = 0x1A0;
  f.fd = true;
  f.bitrate_switch = true;
  f.len = 20;
  const auto fz = static_cast<std::uint16_t>(fz_mn);
  f.data[4] = static_cast<std::uint8_t>(fz & 0xFFU);
  f.data[5] = static_cast<std::uint8_t>(fz >> 8U);
  f.data[12] = static_cast<std::uint8_t>(sample_counter & 0xFFU);
  f.data[13] = static_cast<std::uint8_t>(sample_counter >> 8U);
  f.data[16] = sync_counter;
  return f;
}

class ForceTorqueProxySync : public ::testing::Test {
 protected:
  void sync(std::uint8_t counter) {
    now += 1ms;
    proxy.begin_cycle(counter, now);
  }
  void receive(const can::Frame& frame) { ASSERT_TRUE(proxy.handle(frame, now)); }
  [[nodiscard]] const ForceTorqueReading& reading() const { return proxy.reading(); }
  [[nodiscard]] const ProxyCounters& counters() const { return proxy.counters(); }

  ForceTorqueProxy proxy{{.node = canopen::NodeId{0x20}}};
  std::chrono::microseconds now{5s};
};

TEST_F(ForceTorqueProxySync, OnTime_FreshWithTheEchoedCounter) {
  sync(3);
  receive(sample(2, 3, 1500));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 3);
  EXPECT_DOUBLE_EQ(reading().sample.force_n[2], 1.5);
  EXPECT_EQ(reading().sample.sync_counter, 3);
}

TEST_F(ForceTorqueProxySync, LateAlone_KeptNotFresh_ThenOnTimeWins) {
  sync(3);
  receive(sample(2, 3, 100));
  sync(4);
  sync(5);
  receive(sample(3, 4, 200));  // SYNC 4's sample, in cycle 5
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 4);
  EXPECT_EQ(reading().sample.sample_counter, 3);
  EXPECT_DOUBLE_EQ(reading().sample.force_n[2], 0.2);
  receive(sample(4, 5, 300));
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().stamp.sync_counter, 5);
  EXPECT_DOUBLE_EQ(reading().sample.force_n[2], 0.3);
  EXPECT_EQ(counters().late_frames, 1U);
  EXPECT_EQ(counters().stale_frames, 0U);
  EXPECT_EQ(counters().ambiguous_cycles, 0U);
  EXPECT_EQ(proxy.lost_samples(), 0U);
}

TEST_F(ForceTorqueProxySync, OnTimeThenLate_SameCycle_OnTimeKept) {
  sync(3);
  receive(sample(2, 3, 100));
  sync(4);
  sync(5);
  receive(sample(4, 5, 300));
  receive(sample(3, 4, 200));  // older by its sample counter too
  EXPECT_TRUE(reading().stamp.fresh);
  EXPECT_EQ(reading().sample.sample_counter, 4);
  EXPECT_EQ(counters().late_frames, 1U);
  EXPECT_EQ(counters().stale_frames, 0U);
  EXPECT_EQ(proxy.lost_samples(), 1U);  // sample 3 was missing when 4 came after 2
}

TEST_F(ForceTorqueProxySync, EchoOfTheCurrentSyncWithACounterBehind_Stale) {
  sync(3);
  receive(sample(10, 3));
  sync(4);
  receive(sample(9, 4));
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().sample.sample_counter, 10);
  EXPECT_EQ(counters().stale_frames, 1U);
  EXPECT_EQ(counters().late_frames, 0U);
}

TEST_F(ForceTorqueProxySync, SyncWithoutCounter_TwoDifferentSamplesAmbiguousNewerKept) {
  sync(0);
  receive(sample(7, 0));
  receive(sample(8, 0));
  EXPECT_FALSE(reading().stamp.fresh);
  EXPECT_EQ(reading().sample.sample_counter, 8);
  EXPECT_EQ(counters().ambiguous_cycles, 1U);
  EXPECT_EQ(counters().late_frames, 0U);
}

}  // namespace
}  // namespace handrig::nodes::testing
