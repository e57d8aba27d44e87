// The cyclic path (nodes' step, the master's begin/receive/end cycle, the proxies) allocates
// nothing once set up: operator new is counted around 200 cycles of the whole hand, and around
// 200 more in which readings are held (a fifth of finger 0's process data lost on the bus, its
// tactile scans overdue) and a silent device is lost past the staleness budget.

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "hand_fixture.hpp"
#include "handrig/canopen/sdo_client.hpp"

namespace handrig::nodes::testing {
namespace {

TEST(NoAllocation, TwoHundredCyclesOfTheWholeHand_AllocateNothing) {
  HandOnVirtualBus hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  hand.fingers[0].joints.sample.position_rad = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const JointArray targets{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  auto control_law = [&] {
    for (auto& p : hand.joint_proxies) p->command_positions(targets);
  };
  const can::testing::AllocationWindow window;
  for (int c = 0; c < 200; ++c) hand.cycle(control_law);
  EXPECT_EQ(window.allocations(), 0U);
  EXPECT_TRUE(hand.master->all_in(DeviceState::operational));
  EXPECT_EQ(hand.tactile_proxies[0]->scans_completed(), 20U);  // 204 cycles, one scan per 10
}

TEST(NoAllocation, HeldReadingsAndADeviceLostPastTheBudget_AllocateNothing) {
  HandOnVirtualBus hand{{}, 5};
  // Set-up (allocates): a fifth of finger 0's TPDOs (0x190 joint, 0x1A0 F/T, 0x1B0 tactile) lost.
  for (const std::uint32_t id : {0x190U, 0x1A0U, 0x1B0U})
    hand.bus.add_fault({.kind = can::FaultKind::drop, .id = id, .id_mask = 0x7FF, .probability_ppm = 200'000});
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  const can::testing::AllocationWindow window;
  bool held_joint = false;
  bool overdue = false;
  for (int c = 0; c < 200; ++c) {
    if (c == 100) hand.ft_running[2] = false;  // silent from here: lost 6 cycles later
    hand.cycle([&] {
      for (auto& p : hand.joint_proxies) p->command_positions({});
      held_joint = held_joint || !hand.joint_proxies[0]->reading().stamp.fresh;
      overdue = overdue || hand.tactile_proxies[0]->scan_overdue();
    });
  }
  EXPECT_EQ(window.allocations(), 0U);
  EXPECT_TRUE(held_joint);  // every path was taken
  EXPECT_TRUE(overdue);
  EXPECT_EQ(hand.ft_proxies[2]->state(), DeviceState::lost);
  EXPECT_EQ(hand.ft_proxies[2]->counters().staleness_timeouts, 1U);
}

// A tool's SDO transfers with the devices while the cycle runs (the nodes' servers over their
// dictionaries: segmented uploads, expedited downloads and uploads, aborts): nothing allocates.
TEST(NoAllocation, SdoTransfersDuringTheCycle_AllocateNothing) {
  HandOnVirtualBus hand;
  can::VirtualChannel tool{hand.bus, "tool"};
  canopen::SdoClient client{64};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  const std::array<std::uint8_t, 4> window_urad{0x50, 0xC3, 0x00, 0x00};  // 50000
  int started = 0;
  int completed = 0;
  int aborted = 0;
  const can::testing::AllocationWindow window;
  for (int c = 0; c < 200; ++c) {
    hand.cycle([&] {
      for (auto& p : hand.joint_proxies) p->command_positions({});
      can::Received r{};
      can::Frame request{};
      while (!tool.receive(r, std::chrono::nanoseconds{0})) {
        const canopen::SdoClientStep step = client.on_response(r.frame, request);
        if (step.has_request()) (void)tool.send(request);
        if (step.outcome == canopen::SdoClientOutcome::completed) ++completed;
        if (step.outcome == canopen::SdoClientOutcome::aborted_by_server) ++aborted;
      }
      if (client.busy()) return;
      const canopen::NodeId node{static_cast<std::uint8_t>(0x10 + started % 3)};
      canopen::CodecStatus status{};
      switch (started % 4) {
        case 0: status = client.start_upload(node, {0x1008, 0}, request); break;  // segmented
        case 1: status = client.start_download(node, {0x6065, 0}, window_urad, request); break;
        case 2: status = client.start_upload(node, {0x7064, 0}, request); break;
        default: status = client.start_upload(node, {0x3000, 0}, request); break;  // no such object
      }
      ASSERT_EQ(status, canopen::CodecStatus::ok);
      ++started;
      (void)tool.send(request);
    });
  }
  EXPECT_EQ(window.allocations(), 0U);
  EXPECT_GT(completed, 20);
  EXPECT_GT(aborted, 5);
  EXPECT_TRUE(hand.master->all_in(DeviceState::operational));
}

}  // namespace
}  // namespace handrig::nodes::testing
