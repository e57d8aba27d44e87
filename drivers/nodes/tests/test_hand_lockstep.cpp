// The whole hand (3 fingers x joint controller, F/T sensor, tactile array) on the in-process
// bus in lockstep: bring-up, the cyclic exchange with scripted hardware, heartbeat loss, EMCY,
// fault and fault reset. Expected numbers are derived by hand in the comments.

#include <gtest/gtest.h>

#include "hand_fixture.hpp"

namespace handrig::nodes::testing {
namespace {

using canopen::DriveState;

TEST(HandLockstep, PowerOn_AllNineDevicesSeenPreOperational) {
  HandOnVirtualBus hand;
  EXPECT_TRUE(hand.master->all_in(DeviceState::unconfigured));
  hand.power_on();
  EXPECT_TRUE(hand.master->all_in(DeviceState::pre_operational));
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(hand.joint_proxies[f]->counters().boot_ups, 1U);
    EXPECT_EQ(hand.joint_nodes[f]->nmt_state(), canopen::NmtState::pre_operational);
    EXPECT_EQ(hand.joint_nodes[f]->drive_state(), DriveState::switch_on_disabled);
  }
}

TEST(HandLockstep, BringUp_AllNineOperationalAfterFourCycles) {
  HandOnVirtualBus hand;
  hand.power_on();
  // Cycle 1: NMT start + SYNC 1; the drives report switch on disabled, the proxies answer
  // shutdown. Cycle 2: ready to switch on -> switch on. Cycle 3: switched on -> enable
  // operation. Cycle 4: operation enabled: every device operational.
  EXPECT_EQ(hand.bring_up(), 4);
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(hand.joint_nodes[f]->drive_state(), DriveState::operation_enabled);
    EXPECT_EQ(hand.joint_proxies[f]->drive_state(), DriveState::operation_enabled);
    EXPECT_EQ(hand.ft_nodes[f]->nmt_state(), canopen::NmtState::operational);
    EXPECT_EQ(hand.tactile_nodes[f]->nmt_state(), canopen::NmtState::operational);
    EXPECT_TRUE(hand.fingers[f].joints.energised);
  }
  EXPECT_EQ(hand.sink.reports, 0);
}

TEST(HandLockstep, CyclicExchange_ValuesRoundTripWithDocumentedScaling) {
  HandOnVirtualBus hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  Finger& finger = hand.fingers[1];
  // Positions at 1 urad/count: 0.1234567 rad -> 123457 counts -> 0.123457 rad.
  finger.joints.sample.position_rad = {0.1234567, -0.5, 1.0, 0.0, 2.5, -9.999999};
  // Velocities at 1 urad/s per count: -1.0000004 -> -1000000 counts -> -1.0 rad/s.
  finger.joints.sample.velocity_rad_per_s = {-1.0000004, 0.25, 0.0, 0.0, 0.0, 19.5};
  // Following error at 10 urad/count: 0.0012345 -> 123.45 -> 123 counts -> 0.00123 rad.
  finger.joints.sample.following_error_rad = {0.0012345, 0.0, 0.0, 0.0, 0.0, -0.01};
  // Force at 1 mN/count: 1.23456 N -> 1235 -> 1.235 N; torque at 1e-5 N*m: 0.0123456 -> 0.01235.
  finger.force_torque.reading.force_n = {1.23456, -2.0, 30.0};
  finger.force_torque.reading.torque_n_m = {0.0123456, 0.0, -0.3};
  const JointArray targets{0.2000004, 0.1, 0.0, -0.1, 0.3, 0.4};
  hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_positions(targets); });
  // That cycle's RPDO is applied at the next SYNC (synchronous RPDO), the feedback of which
  // carries the new sample.
  hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_positions(targets); });

  const JointReading& joint = hand.joint_proxies[1]->reading();
  EXPECT_TRUE(joint.stamp.fresh);
  EXPECT_EQ(joint.stamp.sync_counter, 6);  // 4 bring-up cycles + 2
  EXPECT_DOUBLE_EQ(joint.feedback.position_rad[0], 0.123457);
  EXPECT_DOUBLE_EQ(joint.feedback.position_rad[1], -0.5);
  EXPECT_DOUBLE_EQ(joint.feedback.position_rad[5], -9.999999);
  EXPECT_DOUBLE_EQ(joint.feedback.velocity_rad_per_s[0], -1.0);
  EXPECT_DOUBLE_EQ(joint.feedback.velocity_rad_per_s[5], 19.5);
  EXPECT_DOUBLE_EQ(joint.feedback.following_error_rad[0], 0.00123);
  EXPECT_DOUBLE_EQ(joint.feedback.following_error_rad[5], -0.01);
  EXPECT_EQ(joint.feedback.statusword, 0x0237);
  EXPECT_EQ(joint.feedback.mode_display, canopen::OperationMode::cyclic_synchronous_position);
  // The drive got the set-points at 1 urad resolution: 0.2000004 -> 200000 counts -> 0.2 rad.
  EXPECT_DOUBLE_EQ(finger.joints.commanded_position[0], 0.2);
  EXPECT_DOUBLE_EQ(finger.joints.commanded_position[5], 0.4);

  const ForceTorqueReading& ft = hand.ft_proxies[1]->reading();
  EXPECT_TRUE(ft.stamp.fresh);
  EXPECT_EQ(ft.stamp.sync_counter, 6);
  EXPECT_DOUBLE_EQ(ft.sample.force_n[0], 1.235);
  EXPECT_DOUBLE_EQ(ft.sample.force_n[1], -2.0);
  EXPECT_DOUBLE_EQ(ft.sample.force_n[2], 30.0);
  EXPECT_DOUBLE_EQ(ft.sample.torque_n_m[0], 0.01235);
  EXPECT_DOUBLE_EQ(ft.sample.torque_n_m[2], -0.3);
  EXPECT_EQ(ft.sample.sample_counter, 5);  // samples 0..5 in SYNCs 1..6
  EXPECT_EQ(ft.sample.sync_counter, 6);
  EXPECT_EQ(hand.ft_proxies[1]->lost_samples(), 0U);
  // In lockstep every TPDO answers the SYNC of its cycle.
  EXPECT_EQ(joint.feedback.sync_counter, 6);
  EXPECT_EQ(hand.joint_proxies[1]->counters().late_frames, 0U);
  EXPECT_EQ(hand.ft_proxies[1]->counters().late_frames, 0U);
}

TEST(HandLockstep, CyclicVelocityMode_SetPointsReachTheHardware) {
  HandOnVirtualBus hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  const JointArray velocities{1.5, -0.000001, 0.0, 0.0, 0.0, -19.999999};
  hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_velocities(velocities); });
  hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_velocities(velocities); });
  EXPECT_EQ(hand.fingers[2].joints.velocity_commands, 1);
  EXPECT_DOUBLE_EQ(hand.fingers[2].joints.commanded_velocity[0], 1.5);
  EXPECT_DOUBLE_EQ(hand.fingers[2].joints.commanded_velocity[1], -0.000001);
  EXPECT_DOUBLE_EQ(hand.fingers[2].joints.commanded_velocity[5], -19.999999);
  EXPECT_EQ(hand.joint_proxies[2]->reading().feedback.mode_display,
            canopen::OperationMode::cyclic_synchronous_velocity);
}

TEST(HandLockstep, TactileScan_ArrivesWholeAfterFiveCycles) {
  HandOnVirtualBus hand;
  for (std::size_t k = 0; k < canopen::kTaxelsPerScan; ++k) {
    hand.fingers[0].tactile.image.taxels[k] = static_cast<std::uint8_t>(k * 3U);
  }
  hand.power_on();
  for (auto& p : hand.tactile_proxies) p->enable();
  for (auto& p : hand.joint_proxies) p->enable();
  for (auto& p : hand.ft_proxies) p->enable();
  // The scan is read at SYNC 1 and its frames 0..4 go out after SYNCs 1..5: complete in cycle 5.
  for (int c = 1; c <= 4; ++c) hand.cycle();
  EXPECT_EQ(hand.tactile_proxies[0]->scans_completed(), 0U);
  hand.cycle();
  const TactileReading& tactile = hand.tactile_proxies[0]->reading();
  ASSERT_EQ(hand.tactile_proxies[0]->scans_completed(), 1U);
  EXPECT_TRUE(tactile.stamp.fresh);
  // The stamp is the SYNC the scan was read at (frame 4 echoes it), 4 cycles before this one.
  EXPECT_EQ(tactile.stamp.sync_counter, 1);
  EXPECT_EQ(tactile.scan.sync_counter, 1);
  EXPECT_EQ(hand.tactile_proxies[0]->sync_age_cycles(tactile.stamp.sync_counter), 4U);
  EXPECT_EQ(tactile.scan.scan_counter, 0);
  EXPECT_EQ(tactile.scan.taxels[0], 0);
  EXPECT_EQ(tactile.scan.taxels[85], 255);   // 85 * 3
  EXPECT_EQ(tactile.scan.taxels[255], 253);  // 765 mod 256
  hand.cycle();
  EXPECT_FALSE(hand.tactile_proxies[0]->reading().stamp.fresh);
  // Cycles 11..15 carry scan 1.
  for (int c = 7; c <= 15; ++c) hand.cycle();
  EXPECT_EQ(hand.tactile_proxies[0]->scans_completed(), 2U);
  EXPECT_EQ(hand.tactile_proxies[0]->reading().scan.scan_counter, 1);
  EXPECT_EQ(hand.tactile_proxies[0]->scans_incomplete(), 0U);
}

TEST(HandLockstep, DeviceSilent_LostWithinTheHeartbeatTimeout) {
  HandOnVirtualBus hand;
  hand.power_on();  // boot-up at t = 1 s: the consumer starts
  ASSERT_EQ(hand.bring_up(), 4);
  // The F/T sensor of finger 2 dies after cycle 4 (t = 1.004 s). Its last heartbeat message was
  // the boot-up at t = 1.000 s (the first heartbeat would be due at 1.100 s). With a 150 ms
  // timeout, it is lost at the first poll with now - 1.000 s > 150 ms: the cycle at t = 1.151 s.
  hand.ft_running[2] = false;
  int cycles = 0;
  while (hand.ft_proxies[2]->state() != DeviceState::lost && cycles < 1000) {
    hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_positions({}); });
    ++cycles;
  }
  // Cycle n of this loop polls at t = 1.004 s + (n - 1) ms; 1.151 s is n = 148.
  EXPECT_EQ(cycles, 148);
  EXPECT_EQ(hand.ft_proxies[2]->counters().heartbeat_timeouts, 1U);
  EXPECT_EQ(hand.ft_proxies[1]->state(), DeviceState::operational);
  EXPECT_EQ(hand.joint_proxies[2]->state(), DeviceState::operational);
  // Its reading went stale at the first silent cycle and stayed so.
  EXPECT_FALSE(hand.ft_proxies[2]->reading().stamp.fresh);
  EXPECT_EQ(hand.ft_proxies[2]->reading().stamp.sync_counter, 4);
  EXPECT_EQ(hand.ft_proxies[2]->counters().cycles_without_data, 147U);
}

TEST(HandLockstep, MasterSilent_DrivesFaultWithHeartbeatError) {
  HandOnVirtualBus hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  // The master's heartbeat went out at t = 1.001 s (cycle 1). If the master stops, the nodes'
  // consumers (150 ms) time out at their first step after 1.151 s.
  for (int c = 0; c < 200; ++c) {
    hand.now += 1ms;
    hand.bus.advance_time(1ms);
    hand.step_nodes();
  }
  hand.bus.deliver();
  hand.master->receive(hand.now, hand.master_channel);
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_TRUE(hand.joint_nodes[f]->fault_active(canopen::emcy_code::heartbeat_error));
    EXPECT_TRUE(hand.ft_nodes[f]->fault_active(canopen::emcy_code::heartbeat_error));
    EXPECT_EQ(hand.joint_proxies[f]->last_emergency().error_code, canopen::emcy_code::heartbeat_error);
    EXPECT_EQ(hand.joint_proxies[f]->state(), DeviceState::fault);
  }
}

TEST(HandLockstep, HardwareFault_EmcyFaultThenFaultResetRecovers) {
  HandOnVirtualBus hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  auto command_all = [&] { for (auto& p : hand.joint_proxies) p->command_positions({}); };
  Finger& finger = hand.fingers[0];
  finger.joints.fault = {.emcy_code = canopen::emcy_code::motor_overcurrent,
                         .error_register = canopen::error_register::current,
                         .manufacturer = {3, 0, 0, 0, 0}};
  hand.cycle(command_all);  // SYNC 5: fault detected: EMCY, fault reaction active
  JointControllerProxy& proxy = *hand.joint_proxies[0];
  EXPECT_EQ(proxy.state(), DeviceState::fault);
  EXPECT_EQ(proxy.last_emergency().error_code, canopen::emcy_code::motor_overcurrent);
  // Error register: current (0x02) | generic (0x01).
  EXPECT_EQ(proxy.device_error_register(), 0x03);
  EXPECT_EQ(proxy.last_emergency().manufacturer[0], 3);
  EXPECT_EQ(proxy.drive_state(), DriveState::fault_reaction_active);
  hand.cycle(command_all);  // SYNC 6: fault
  EXPECT_EQ(proxy.drive_state(), DriveState::fault);
  EXPECT_FALSE(finger.joints.energised);
  EXPECT_FALSE(proxy.enable_wanted());

  // A reset while the over-current persists is refused.
  proxy.fault_reset();
  for (int c = 0; c < 3; ++c) hand.cycle(command_all);
  EXPECT_EQ(proxy.drive_state(), DriveState::fault);

  finger.joints.fault = {};
  proxy.fault_reset();
  hand.cycle(command_all);  // writes 0x0000
  hand.cycle(command_all);  // applies 0x0000; writes 0x0080
  hand.cycle(command_all);  // applies the rising edge: transition 15, EMCY 0x0000
  EXPECT_EQ(proxy.drive_state(), DriveState::switch_on_disabled);
  EXPECT_EQ(proxy.last_emergency().error_code, canopen::emcy_code::error_reset);
  EXPECT_EQ(proxy.device_error_register(), 0);
  EXPECT_EQ(proxy.state(), DeviceState::pre_operational);
  proxy.enable();
  // Nothing was written in the cycle that reported the reset, so the sequence takes 4 more:
  // writes shutdown, switch on, enable operation; the fourth SYNC reports operation enabled.
  for (int c = 0; c < 3; ++c) hand.cycle(command_all);
  EXPECT_EQ(proxy.drive_state(), DriveState::switched_on);
  hand.cycle(command_all);
  EXPECT_EQ(proxy.state(), DeviceState::operational);
  EXPECT_TRUE(finger.joints.energised);
}

TEST(HandLockstep, ControllerStopsCommanding_DriveQuickStopsAfterThreeCycles) {
  HandOnVirtualBus hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  // SYNCs 5, 6, 7 come without an RPDO: at the third the drive sends EMCY 0x8250 and
  // quick-stops; at SYNC 8 the quick stop completes (switch on disabled).
  hand.cycle();
  hand.cycle();
  EXPECT_EQ(hand.joint_proxies[0]->drive_state(), DriveState::operation_enabled);
  hand.cycle();
  EXPECT_EQ(hand.joint_proxies[0]->drive_state(), DriveState::quick_stop_active);
  EXPECT_EQ(hand.joint_proxies[0]->last_emergency().error_code, canopen::emcy_code::rpdo_timeout);
  // An event, not a fault: the error register stays 0.
  EXPECT_EQ(hand.joint_proxies[0]->device_error_register(), 0);
  EXPECT_EQ(hand.fingers[0].joints.quick_stops, 1);
  hand.cycle();
  EXPECT_EQ(hand.joint_proxies[0]->drive_state(), DriveState::switch_on_disabled);
  EXPECT_EQ(hand.joint_proxies[0]->state(), DeviceState::pre_operational);
  EXPECT_FALSE(hand.fingers[0].joints.energised);
}

TEST(HandLockstep, ForceTorqueTare_AppliedAtNextSyncAndRefusedWhileSaturated) {
  HandOnVirtualBus hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  auto command_all = [&] { for (auto& p : hand.joint_proxies) p->command_positions({}); };
  Finger& finger = hand.fingers[0];
  finger.force_torque.reading.force_n = {0.5, 0.0, 2.0};
  hand.ft_proxies[0]->request_tare();
  hand.cycle(command_all);  // tare sent after this cycle's sample
  hand.cycle(command_all);  // applied on this SYNC's raw sample: reads 0 with tare active
  EXPECT_TRUE(hand.ft_proxies[0]->reading().sample.status.tare_active);
  EXPECT_DOUBLE_EQ(hand.ft_proxies[0]->reading().sample.force_n[2], 0.0);
  finger.force_torque.reading.force_n = {0.5, 0.0, 3.0};
  hand.cycle(command_all);
  EXPECT_DOUBLE_EQ(hand.ft_proxies[0]->reading().sample.force_n[2], 1.0);

  finger.force_torque.reading.saturated[2] = true;
  hand.ft_proxies[0]->request_tare();
  hand.cycle(command_all);
  hand.cycle(command_all);
  EXPECT_EQ(hand.ft_proxies[0]->last_emergency().error_code, canopen::emcy_code::force_torque_tare_failed);
  EXPECT_EQ(hand.ft_proxies[0]->last_emergency().manufacturer[0], 2);  // Fz
  EXPECT_EQ(hand.ft_proxies[0]->state(), DeviceState::operational);    // an event, not a fault
  // The saturated axis reads +32.767 N, and the offset is unchanged (Fz offset 2.0 N).
  EXPECT_DOUBLE_EQ(hand.ft_proxies[0]->reading().sample.force_n[2], 32.767);
  EXPECT_TRUE(hand.ft_proxies[0]->reading().sample.status.saturated[2]);
  EXPECT_DOUBLE_EQ(hand.ft_nodes[0]->tare_offset()[2], 2.0);
}

TEST(HandLockstep, DeviceReset_ProxyFollowsTheRestartAndBringsItBackUp) {
  HandOnVirtualBus hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  auto command_all = [&] { for (auto& p : hand.joint_proxies) p->command_positions({}); };
  hand.master->send_nmt(canopen::NmtCommand::reset_node, canopen::joint_controller_node(1).value, hand.master_channel);
  hand.bus.deliver();
  hand.step_nodes();  // the node restarts and sends its boot-up message
  hand.bus.deliver();
  hand.master->receive(hand.now, hand.master_channel);
  EXPECT_EQ(hand.joint_proxies[1]->counters().boot_ups, 2U);
  EXPECT_EQ(hand.joint_proxies[1]->state(), DeviceState::pre_operational);
  // enable() is still wanted: NMT start again, then the 402 sequence (4 cycles as at power-on).
  hand.joint_proxies[1]->enable();
  for (int c = 0; c < 4; ++c) hand.cycle(command_all);
  EXPECT_EQ(hand.joint_proxies[1]->state(), DeviceState::operational);
}

}  // namespace
}  // namespace handrig::nodes::testing
