// The per-SYNC arrival book each proxy keeps (DeviceProxy::owes_data / delivered / settle_cycle)
// and BusMaster::cycle_complete over it, on frames built byte by byte from docs/handrig.dbc as
// the proxies' own tests build them. Expected values by hand from docs/protocol.md: a joint
// controller owes feedback to every SYNC once it is on the bus; one that missed a SYNC is not
// owed again until it sends; a tactile array owes frame i + 1 the SYNC after frame i, and frame 0
// of the next scan P - 4 SYNCs after frame 4 (P the scan period).

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>

#include "dbc_frames.hpp"
#include "handrig/nodes/bus_master.hpp"
#include "handrig/nodes/joint_controller_proxy.hpp"
#include "handrig/nodes/tactile_proxy.hpp"

namespace handrig::nodes::testing {
namespace {

using namespace std::chrono_literals;

can::Frame feedback(std::uint8_t sync_counter) { return joint_feedback(sync_counter); }
can::Frame scan_frame(std::uint8_t index, std::uint8_t scan_counter, std::uint8_t sync_counter = 0) {
  return tactile_scan_frame(index, scan_counter, 0, sync_counter);
}

/// One proxy, cycle by cycle as a master drives it: the last cycle settled, then the next SYNC.
template <typename Proxy, std::uint8_t kNode>
class Book : public ::testing::Test {
 protected:
  void sync(std::uint8_t counter) {
    proxy.settle_cycle();
    now += 1ms;
    proxy.begin_cycle(counter, now);
  }
  void receive(const can::Frame& frame) { ASSERT_TRUE(proxy.handle(frame, now)); }
  Proxy proxy{ProxyConfig{.node = canopen::NodeId{kNode}}};  // default schedules: a scan every 10 SYNCs
  std::chrono::microseconds now{5s};
};

class JointBook : public Book<JointControllerProxy, 0x10> {};  // JointFeedback at 0x190
class TactileBook : public Book<TactileProxy, 0x30> {};         // Tactile at 0x1B0

TEST_F(JointBook, NothingHeardYet_OwesNothing) {
  sync(1);
  EXPECT_FALSE(proxy.owes_data());
}

TEST_F(JointBook, OnTheBus_OwesEverySyncAndDeliversWithTheFreshAnswer) {
  sync(1);
  receive(feedback(1));  // first frame: now on the bus
  sync(2);
  EXPECT_TRUE(proxy.owes_data());
  EXPECT_FALSE(proxy.delivered());
  receive(feedback(2));
  EXPECT_TRUE(proxy.delivered());
}

TEST_F(JointBook, MissedOneSync_NotOwedUntilItSendsAgain) {
  sync(1);
  receive(feedback(1));
  sync(2);  // owed, nothing comes
  EXPECT_TRUE(proxy.owes_data());
  sync(3);  // the miss settled: not waited for
  EXPECT_FALSE(proxy.owes_data());
  sync(4);
  EXPECT_FALSE(proxy.owes_data());
  receive(feedback(4));  // it answers again (owed nothing this cycle, so delivered is moot)
  sync(5);
  EXPECT_TRUE(proxy.owes_data());
}

TEST_F(JointBook, LateAnswerOnly_NotDeliveredButStillAnswering) {
  sync(1);
  receive(feedback(1));
  sync(2);
  sync(3);  // SYNC 2's miss settled...
  receive(feedback(2));  // ...and its answer comes now, late
  sync(4);
  EXPECT_TRUE(proxy.owes_data());
  receive(feedback(1));  // an answer to an old SYNC: process data, not this SYNC's
  EXPECT_FALSE(proxy.delivered());
  sync(5);  // it sent something: still waited for
  EXPECT_TRUE(proxy.owes_data());
}

TEST_F(TactileBook, FramesOwedAtTheirSyncs_ThenTheNextScanAtThePeriod) {
  sync(1);
  EXPECT_FALSE(proxy.owes_data());  // the schedule is not known yet
  receive(scan_frame(0, 0));        // scan read at SYNC 1: frame 0 in cycle 1
  for (std::uint8_t i = 1; i < 5; ++i) {
    sync(static_cast<std::uint8_t>(1 + i));
    EXPECT_TRUE(proxy.owes_data()) << "frame " << int{i};
    EXPECT_FALSE(proxy.delivered());
    receive(scan_frame(i, 0, 1));
    EXPECT_TRUE(proxy.delivered());
  }
  // Frame 4 came in cycle 5; the next scan is read at SYNC 11 (period 10): cycles 6..10 owe nothing.
  for (std::uint8_t c = 6; c <= 10; ++c) {
    sync(c);
    EXPECT_FALSE(proxy.owes_data()) << "cycle " << int{c};
  }
  sync(11);
  EXPECT_TRUE(proxy.owes_data());
}

TEST_F(TactileBook, AFrameOwedDoesNotCome_NothingOwedUntilTheArraySendsAgain) {
  sync(1);
  receive(scan_frame(0, 0));
  sync(2);
  EXPECT_TRUE(proxy.owes_data());  // frame 1, which does not come
  sync(3);
  EXPECT_FALSE(proxy.owes_data());
  receive(scan_frame(0, 1));  // a new scan starts: frame 1 owed next
  sync(4);
  EXPECT_TRUE(proxy.owes_data());
}

TEST(BusMasterBook, CycleCompleteOnlyWhenEveryDeviceOwingDataDelivered) {
  JointControllerProxy joint{{.node = canopen::NodeId{0x10}}};
  TactileProxy tactile{{.node = canopen::NodeId{0x30}}};
  const std::array<DeviceProxy*, 2> proxies{&joint, &tactile};
  BusMaster master{BusMasterConfig{}, proxies};
  std::chrono::microseconds now{5s};
  // Both heard from in cycle 1 (the joint's feedback, the tactile array's frame 0).
  master.dispatch(scan_frame(0, 0), now);
  master.dispatch(feedback(0), now);
  master.settle_cycle();
  now += 1ms;
  for (DeviceProxy* p : proxies) p->begin_cycle(2, now);  // as BusMaster::begin_cycle does with SYNC 2
  EXPECT_TRUE(joint.owes_data());
  EXPECT_TRUE(tactile.owes_data());
  EXPECT_FALSE(master.cycle_complete());
  master.dispatch(feedback(2), now);
  EXPECT_FALSE(master.cycle_complete());  // frame 1 still owed
  master.dispatch(scan_frame(1, 0), now);
  EXPECT_TRUE(master.cycle_complete());
}

}  // namespace
}  // namespace handrig::nodes::testing
