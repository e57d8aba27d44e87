// Device nodes and controller proxies on a real SocketCAN bus (vcan, natively or under UML):
// NMT bring-up of the whole hand, heartbeat loss, and the full cyclic exchange between a
// controller process and a device process (fork), in lockstep: each side waits for the frames
// it needs, nothing sleeps.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>

#include "handrig/can/socketcan_channel.hpp"
#include "node_lockstep.hpp"

namespace handrig::nodes::vcan_test {
namespace {

using can::SocketCanChannel;
using can::vcan_test::bus_interface;
using can::vcan_test::wait_exit_status;

class NodesOnVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    iface = bus_interface();
    ASSERT_FALSE(iface.empty());
  }
  std::string iface{};
};

/// Power-on and bring-up in one process, two sockets; returns the cycles bring-up took.
int bring_up(DeviceSide& devices, can::Channel& device_channel, ControllerSide& controller,
             can::Channel& controller_channel) {
  devices.poll(device_channel);  // 9 boot-up messages
  EXPECT_TRUE(controller.receive_until(controller_channel,
                                       [&] { return controller.master->all_in(DeviceState::pre_operational); }));
  controller.enable_all();
  for (int cycle = 1; cycle <= 20; ++cycle) {
    controller.begin_cycle(controller_channel);
    if (!devices.run_until_sync(device_channel)) return -1;
    if (!controller.receive_until(controller_channel, [&] { return controller.cycle_data_complete(); })) return -1;
    for (std::size_t f = 0; f < kFingers; ++f) controller.joints[f]->command_positions(targets_for(cycle, f));
    controller.end_cycle(controller_channel);
    if (controller.master->all_in(DeviceState::operational)) return cycle;
  }
  return -1;
}

TEST_F(NodesOnVcan, NmtBringUp_AllNineDevicesOperational) {
  SocketCanChannel device_channel{iface, {.fd = true}};
  SocketCanChannel controller_channel{iface, {.fd = true}};
  DeviceSide devices;
  ControllerSide controller;
  // As on the in-process bus: NMT start + 3 steps of CiA 402, the 4th SYNC shows operation enabled.
  EXPECT_EQ(bring_up(devices, device_channel, controller, controller_channel), 4);
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(devices.joints[f]->nmt_state(), canopen::NmtState::operational);
    EXPECT_EQ(devices.joints[f]->drive_state(), canopen::DriveState::operation_enabled);
    EXPECT_EQ(controller.joints[f]->counters().boot_ups, 1U);
  }
  EXPECT_EQ(controller.sink.reports, 0);
  EXPECT_EQ(controller.master->counters().frames_unclaimed, 0U);
}

TEST_F(NodesOnVcan, HeartbeatLoss_DetectedWithinTheTimeout) {
  SocketCanChannel device_channel{iface, {.fd = true}};
  SocketCanChannel controller_channel{iface, {.fd = true}};
  DeviceSide devices;
  ControllerSide controller;
  ASSERT_EQ(bring_up(devices, device_channel, controller, controller_channel), 4);
  // The F/T sensor of finger 1 (index 4 in DeviceSide::order: tactile 0..2, F/T 3..5) dies.
  devices.running[4] = false;
  const auto died_at = controller.bus_time;
  int cycle = 4;
  while (controller.force_torque[1]->state() != DeviceState::lost) {
    ++cycle;
    ASSERT_LT(cycle, 100'000) << "never lost";
    controller.begin_cycle(controller_channel);
    ASSERT_TRUE(devices.run_until_sync(device_channel));
    ASSERT_TRUE(controller.receive_until(controller_channel, [&] {
      return controller.cycle_data_complete({false, false, false, false, true, false});
    }));
    for (std::size_t f = 0; f < kFingers; ++f) controller.joints[f]->command_positions(targets_for(cycle, f));
    controller.end_cycle(controller_channel);
  }
  const auto detected_after = controller.bus_time - died_at;
  // In bus time: its last sign of life is its boot-up at 0 (heartbeats every 100 ms, the first
  // due at 100 ms); it dies at 4 ms; the consumer's timeout is 150 ms from the boot-up, passed
  // when more than 150 ms have elapsed (HeartbeatConsumer::poll): lost at the poll of cycle 151,
  // 151 ms - 4 ms = 147 ms after it died.
  EXPECT_EQ(detected_after, 147ms) << "cycles " << cycle;
  EXPECT_EQ(controller.force_torque[1]->counters().heartbeat_timeouts, 1U);
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(controller.joints[f]->state(), DeviceState::operational);
    if (f != 1) {
      EXPECT_EQ(controller.force_torque[f]->state(), DeviceState::operational);
    }
  }
  std::printf("heartbeat loss detected after %lld us, %d cycles\n",
              static_cast<long long>(detected_after.count()), cycle - 4);
}

// The device process: 9 nodes on their own socket, handling frames as they come, until the
// controller sends NMT stop to all. Exit status 0 if every SYNC was handled in operational.
int run_device_process(const std::string& iface) {
  try {
    SocketCanChannel channel{iface, {.fd = true}};
    DeviceSide devices;
    devices.poll(channel);
    can::Received r{};
    for (;;) {
      if (channel.receive(r, kGuard)) return 10;  // the controller went silent
      if (r.kind != can::Received::Kind::frame) continue;
      devices.handle(r.frame, channel);
      if (r.frame.id == canopen::kNmtCobId && r.frame.len == 2 && r.frame.data[0] == 0x02 && r.frame.data[1] == 0) {
        break;
      }
    }
    for (const DeviceNode* node : devices.order) {
      if (node->counters().malformed_frames != 0 || node->counters().sync_cycles_missed != 0) return 11;
      if (node->counters().send_errors != 0) return 12;
    }
    return 0;
  } catch (...) {
    return 13;
  }
}

TEST_F(NodesOnVcan, TwoProcesses_FullCyclicExchangeInLockstep) {
  SocketCanChannel controller_channel{iface, {.fd = true}};  // bound before the devices boot
  const pid_t device_process = ::fork();
  ASSERT_GE(device_process, 0);
  if (device_process == 0) ::_exit(run_device_process(iface));

  ControllerSide controller;
  ASSERT_TRUE(controller.receive_until(controller_channel,
                                       [&] { return controller.master->all_in(DeviceState::pre_operational); }));
  controller.enable_all();
  constexpr int kCycles = 300;
  int operational_from = 0;
  int checked_joint_values = 0;
  int checked_wrenches = 0;
  for (int cycle = 1; cycle <= kCycles; ++cycle) {
    controller.begin_cycle(controller_channel);
    ASSERT_TRUE(controller.receive_until(controller_channel, [&] { return controller.cycle_data_complete(); }))
        << "cycle " << cycle;
    if (operational_from == 0 && controller.master->all_in(DeviceState::operational)) operational_from = cycle;
    for (std::size_t f = 0; f < kFingers; ++f) {
      const JointReading& joint = controller.joints[f]->reading();
      EXPECT_EQ(joint.stamp.sync_counter, controller.master->last_sync_counter());
      // The set-point sent after SYNC k is applied at SYNC k+1, and these joints reach it at
      // once: from the second operational cycle on, the feedback is the previous cycle's target.
      if (operational_from != 0 && cycle > operational_from) {
        const JointArray expected = targets_for(cycle - 1, f);
        for (std::size_t j = 0; j < expected.size(); ++j) {
          ASSERT_NEAR(joint.feedback.position_rad[j], expected[j], 0.5e-6) << "cycle " << cycle << " finger " << f;
        }
        ++checked_joint_values;
      }
      // Sample n reads (n + 1) mN.
      const ForceTorqueReading& ft = controller.force_torque[f]->reading();
      ASSERT_DOUBLE_EQ(ft.sample.force_n[0], 0.001 * (ft.sample.sample_counter + 1));
      ++checked_wrenches;
    }
    for (std::size_t f = 0; f < kFingers; ++f) controller.joints[f]->command_positions(targets_for(cycle, f));
    controller.end_cycle(controller_channel);
  }
  controller.master->send_nmt(canopen::NmtCommand::stop_remote_node, canopen::kNmtAllNodes, controller_channel);
  EXPECT_EQ(wait_exit_status(device_process), 0);

  EXPECT_EQ(operational_from, 4);
  EXPECT_EQ(checked_joint_values, 3 * (kCycles - 4));
  EXPECT_EQ(checked_wrenches, 3 * kCycles);
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(controller.force_torque[f]->lost_samples(), 0U);
    EXPECT_EQ(controller.joints[f]->counters().cycles_without_data, 0U);
    // Lockstep waits for each cycle's answers: none may come late.
    EXPECT_EQ(controller.joints[f]->counters().late_frames, 0U);
    EXPECT_EQ(controller.force_torque[f]->counters().late_frames, 0U);
    // 300 cycles: scans read at SYNCs 1, 11, ..., 291; each complete 4 cycles later: 30 scans.
    EXPECT_EQ(controller.tactile[f]->scans_completed(), 30U);
    EXPECT_EQ(controller.tactile[f]->scans_incomplete(), 0U);
    // Scan 29: taxel k reads (k + 29) mod 256.
    EXPECT_EQ(controller.tactile[f]->reading().scan.scan_counter, 29);
    EXPECT_EQ(controller.tactile[f]->reading().scan.taxels[0], 29);
    EXPECT_EQ(controller.tactile[f]->reading().scan.taxels[255], (255 + 29) % 256);
  }
  EXPECT_EQ(controller.sink.reports, 0);
  EXPECT_TRUE(controller.master->all_in(DeviceState::operational));
}

}  // namespace
}  // namespace handrig::nodes::vcan_test
