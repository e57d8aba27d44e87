// Every fault kind once, on the in-process bus in lockstep, observed by the proxies of
// drivers/nodes as docs/protocol.md says they observe it; nothing crashes and the other devices
// carry on. Expected cycle numbers are derived in the comments from the protocol's timing.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "emulated_hand.hpp"

namespace handrig::emulator::testing {
namespace {

constexpr DeviceRef joint(std::uint8_t f) { return {.kind = DeviceKind::joint_controller, .finger = f}; }
constexpr DeviceRef ft(std::uint8_t f) { return {.kind = DeviceKind::force_torque, .finger = f}; }
constexpr DeviceRef tactile(std::uint8_t f) { return {.kind = DeviceKind::tactile, .finger = f}; }

EmulatorConfig with_fault(const FaultSpec& spec) {
  EmulatorConfig config{};
  config.faults.push_back(spec);
  return config;
}

/// Cycles (holding the grasp) until the emulator has handled SYNC `cycle`.
void run_to(EmulatedHand& hand, std::uint64_t cycle) {
  while (hand.emulator->cycles() < cycle) hand.cycle_holding();
}

bool others_operational(const EmulatedHand& hand, const nodes::DeviceProxy* except) {
  for (std::size_t f = 0; f < kFingers; ++f) {
    for (const nodes::DeviceProxy* p : {static_cast<const nodes::DeviceProxy*>(hand.joints[f].get()),
                                        static_cast<const nodes::DeviceProxy*>(hand.ft[f].get()),
                                        static_cast<const nodes::DeviceProxy*>(hand.tactile[f].get())}) {
      if (p != except && p->state() != nodes::DeviceState::operational) return false;
    }
  }
  return true;
}

TEST(EmulatorFaults, Silent_ProxyLostWithinTheHeartbeatTimeoutAndBackAfterIt) {
  EmulatedHand hand{with_fault({.device = ft(2), .kind = FaultKind::silent, .start_cycle = 10, .duration_cycles = 200})};
  hand.power_on();  // boot-up messages at t = 1.000 s
  ASSERT_EQ(hand.bring_up(), 4);
  // Cycle k runs at t = 1 s + (k - 1) ms. The sensor's last heartbeat message is its boot-up at
  // 1.000 s (the first heartbeat, due at 1.100 s, is silenced); the proxy's consumer (150 ms)
  // times out at the first poll with t - 1.000 s > 150 ms: cycle 152.
  while (hand.ft[2]->state() != nodes::DeviceState::lost && hand.emulator->cycles() < 400) hand.cycle_holding();
  EXPECT_EQ(hand.emulator->cycles(), 152U);
  EXPECT_EQ(hand.ft[2]->counters().heartbeat_timeouts, 1U);
  EXPECT_TRUE(others_operational(hand, hand.ft[2].get()));
  // It talks again from cycle 210; its next heartbeat is due at t = 1.300 s (cycle 301).
  run_to(hand, 300);
  EXPECT_EQ(hand.ft[2]->state(), nodes::DeviceState::lost);
  run_to(hand, 301);
  EXPECT_EQ(hand.ft[2]->state(), nodes::DeviceState::operational);
  ASSERT_GE(hand.events.events.size(), 3U);
  EXPECT_EQ(hand.events.events[1].kind, EventKind::fault_start);
  EXPECT_EQ(hand.events.events[1].cycle, 10U);
  EXPECT_DOUBLE_EQ(hand.events.events[1].time_s, 1.009);
  EXPECT_EQ(hand.events.events[2].kind, EventKind::fault_end);
  EXPECT_EQ(hand.events.events[2].cycle, 210U);
}

TEST(EmulatorFaults, Emcy_JointFaultsWithTheCodeAndRecoversAfterAFaultReset) {
  EmulatedHand hand{with_fault({.device = joint(0), .kind = FaultKind::emcy, .start_cycle = 10, .duration_cycles = 20})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 10);
  nodes::JointControllerProxy& proxy = *hand.joints[0];
  EXPECT_EQ(proxy.state(), nodes::DeviceState::fault);
  EXPECT_EQ(proxy.last_emergency().error_code, canopen::emcy_code::motor_overcurrent);
  EXPECT_EQ(proxy.device_error_register(), 0x03);  // current | generic
  run_to(hand, 12);
  EXPECT_EQ(proxy.drive_state(), canopen::DriveState::fault);
  EXPECT_TRUE(others_operational(hand, &proxy));
  // A reset while the fault lasts (until cycle 30) is refused.
  proxy.fault_reset();
  run_to(hand, 20);
  EXPECT_EQ(proxy.drive_state(), canopen::DriveState::fault);
  run_to(hand, 31);
  proxy.fault_reset();
  run_to(hand, 34);
  EXPECT_EQ(proxy.last_emergency().error_code, canopen::emcy_code::error_reset);
  EXPECT_EQ(proxy.drive_state(), canopen::DriveState::switch_on_disabled);
  proxy.enable();
  run_to(hand, 40);
  EXPECT_EQ(proxy.state(), nodes::DeviceState::operational);
}

TEST(EmulatorFaults, Emcy_SensorFaultWhileItLasts) {
  EmulatedHand hand{with_fault({.device = ft(1), .kind = FaultKind::emcy, .start_cycle = 10, .duration_cycles = 5})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 10);
  EXPECT_EQ(hand.ft[1]->state(), nodes::DeviceState::fault);
  EXPECT_EQ(hand.ft[1]->last_emergency().error_code, canopen::emcy_code::force_torque_gauge_fault);
  EXPECT_TRUE(hand.ft[1]->reading().sample.status.sensor_fault);
  run_to(hand, 15);  // the fault ends at 15: EMCY 0x0000
  EXPECT_EQ(hand.ft[1]->state(), nodes::DeviceState::operational);
  EXPECT_FALSE(hand.ft[1]->reading().sample.status.sensor_fault);
}

TEST(EmulatorFaults, Late_SamplesArriveTwoCyclesLateAndAreNeverFresh) {
  EmulatedHand hand{with_fault({.device = ft(0), .kind = FaultKind::late, .start_cycle = 20, .duration_cycles = 30,
                                .late_cycles = 2})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 19);
  const nodes::ProxyCounters before = hand.ft[0]->counters();
  // The sample of SYNC k carries sample counter k - 1 (samples count from 0 at SYNC 1) and echoes
  // SYNC counter k (below 240 here). From 20 on each goes out 2 SYNCs later: the proxy sees the
  // answer to SYNC k - 2 in cycle k, which is late (its echo is not k), so never fresh; its values
  // are still the newest there are, so the reading holds them.
  for (std::uint64_t k = 20; k < 50; ++k) {
    hand.cycle_holding();
    ASSERT_EQ(hand.emulator->cycles(), k);
    const nodes::ForceTorqueReading& r = hand.ft[0]->reading();
    EXPECT_FALSE(r.stamp.fresh) << k;
    if (k >= 22) {
      EXPECT_EQ(r.sample.sample_counter, k - 1 - 2) << k;
      EXPECT_EQ(r.stamp.sync_counter, k - 2) << k;
    }
  }
  // Cycles 20..48 counted (a cycle's lack is counted when the next one begins).
  EXPECT_EQ(hand.ft[0]->counters().cycles_without_data - before.cycles_without_data, 29U);
  EXPECT_EQ(hand.ft[0]->counters().late_frames - before.late_frames, 28U);  // the answers to 20..47
  // At 50 the fault ends: the held answers to 48 and 49 still come late (at 50, 51), beside the
  // on-time ones, which are fresh again.
  run_to(hand, 50);
  EXPECT_TRUE(hand.ft[0]->reading().stamp.fresh);
  EXPECT_EQ(hand.ft[0]->reading().sample.sample_counter, 49U);
  run_to(hand, 52);
  EXPECT_TRUE(hand.ft[0]->reading().stamp.fresh);
  EXPECT_EQ(hand.ft[0]->reading().sample.sample_counter, 51U);
  EXPECT_EQ(hand.ft[0]->counters().late_frames - before.late_frames, 30U);
  EXPECT_EQ(hand.ft[0]->counters().ambiguous_cycles, 0U);
  // Sample 48 (the answer to 49, late at 51) was overtaken by the on-time sample 49 at 50: the
  // proxy counts it lost and drops it when it comes.
  EXPECT_EQ(hand.ft[0]->lost_samples(), 1U);
  EXPECT_TRUE(others_operational(hand, nullptr));
}

TEST(EmulatorFaults, Drop_LostSamplesMatchTheFraction) {
  EmulatedHand hand{with_fault({.device = ft(1), .kind = FaultKind::drop, .start_cycle = 10, .duration_cycles = 400,
                                .fraction = 0.25})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 420);
  // 400 Bernoulli(0.25) draws: 100 expected, standard deviation 8.7; 4 sigma either way.
  const std::uint64_t lost = hand.ft[1]->lost_samples();
  EXPECT_GE(lost, 65U);
  EXPECT_LE(lost, 135U);
  EXPECT_EQ(hand.emulator->fault_channel(0).fault_counters().dropped >= lost, true);
  EXPECT_EQ(hand.ft[1]->counters().cycles_without_data, lost);
}

TEST(EmulatorFaults, Duplicate_TheProxyIgnoresEveryCopy) {
  EmulatedHand hand{with_fault({.device = ft(1), .kind = FaultKind::duplicate, .start_cycle = 10, .duration_cycles = 50})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  for (int c = 0; c < 60; ++c) {
    hand.cycle_holding();
    ASSERT_TRUE(hand.ft[1]->reading().stamp.fresh);
  }
  EXPECT_EQ(hand.ft[1]->counters().duplicate_frames, 50U);  // SYNCs 10..59, one copy each
  EXPECT_EQ(hand.ft[1]->lost_samples(), 0U);
}

TEST(EmulatorFaults, CorruptLength_MalformedFramesCountedAndReported) {
  EmulatedHand hand{with_fault({.device = ft(2), .kind = FaultKind::corrupt, .start_cycle = 10, .duration_cycles = 20,
                                .corrupt_mode = CorruptMode::length})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 29);
  EXPECT_EQ(hand.ft[2]->counters().malformed_frames, 20U);
  EXPECT_EQ(hand.sink.reports, 20);
  EXPECT_EQ(hand.sink.last.reason, canopen::CodecStatus::wrong_length);
  EXPECT_EQ(hand.sink.last.cob_id, 0x1A2U);
  EXPECT_FALSE(hand.ft[2]->reading().stamp.fresh);
  run_to(hand, 30);
  EXPECT_TRUE(hand.ft[2]->reading().stamp.fresh);
  EXPECT_TRUE(others_operational(hand, nullptr));
}

TEST(EmulatorFaults, CorruptPayload_GarbageFeedbackIsDroppedAndNothingCrashes) {
  EmulatedHand hand{with_fault({.device = joint(1), .kind = FaultKind::corrupt, .start_cycle = 10, .duration_cycles = 50,
                                .corrupt_mode = CorruptMode::payload})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 60);
  // Random statuswords mostly match no CiA 402 pattern (and positions beyond 10 rad): dropped.
  EXPECT_GT(hand.joints[1]->counters().malformed_frames, 25U);
  EXPECT_GT(hand.sink.reports, 25);
  // The other fingers never noticed.
  for (std::size_t f : {0U, 2U}) {
    EXPECT_EQ(hand.joints[f]->state(), nodes::DeviceState::operational);
    EXPECT_EQ(hand.joints[f]->counters().malformed_frames, 0U);
  }
  EXPECT_EQ(hand.emulator->counters().plant_errors, 0U);
}

TEST(EmulatorFaults, Babble_FloodAtALowerIdIsCountedAndTheHandCarriesOn) {
  EmulatedHand hand{with_fault({.device = joint(0), .kind = FaultKind::babble, .start_cycle = 10, .duration_cycles = 100,
                                .babble_id = 0x050, .babble_frames_per_cycle = 20})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  for (int c = 0; c < 120; ++c) {
    hand.cycle_holding();
    ASSERT_TRUE(others_operational(hand, nullptr)) << "cycle " << hand.emulator->cycles();
    for (std::size_t f = 0; f < kFingers; ++f) ASSERT_TRUE(hand.joints[f]->reading().stamp.fresh);
  }
  EXPECT_EQ(hand.master->counters().frames_unclaimed, 2000U);  // 100 SYNCs x 20 frames at 0x050
  EXPECT_EQ(hand.emulator->fault_channel(0).fault_counters().babbled, 2000U);
}

TEST(EmulatorFaults, StuckSensor_ReadsTheGivenValueWhileThePlantMoves) {
  FaultSpec stuck{.device = ft(0), .kind = FaultKind::stuck, .start_cycle = 10, .duration_cycles = 20};
  stuck.values = {0.0, 0.0, 1.5, 0.0, 0.0, 0.01};
  stuck.values_given = true;
  EmulatorConfig config = with_fault(stuck);
  // And a tactile array stuck at 100 counts (40 kPa) from the scan at SYNC 11.
  FaultSpec taxels{.device = tactile(0), .kind = FaultKind::stuck, .start_cycle = 10, .duration_cycles = 20};
  taxels.values[0] = 100.0;
  taxels.values_given = true;
  config.faults.push_back(taxels);
  EmulatedHand hand{config};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  for (std::uint64_t k = 5; k < 30; ++k) {
    hand.cycle_holding();
    const auto& s = hand.ft[0]->reading().sample;
    if (k >= 10) {
      EXPECT_DOUBLE_EQ(s.force_n[2], 1.5);
      EXPECT_DOUBLE_EQ(s.force_n[0], 0.0);
      EXPECT_DOUBLE_EQ(s.torque_n_m[2], 0.01);
    } else {
      EXPECT_GT(std::fabs(s.force_n[2]), 5.0);
    }
  }
  // The scan read at SYNC 11 completed at 15.
  for (std::uint8_t t : hand.tactile[0]->reading().scan.taxels) ASSERT_EQ(t, 100);
  run_to(hand, 31);
  EXPECT_GT(std::fabs(hand.ft[0]->reading().sample.force_n[2]), 5.0);
}

TEST(EmulatorFaults, StuckWithoutValue_HoldsTheReadingAtItsStart) {
  EmulatedHand hand{with_fault({.device = ft(1), .kind = FaultKind::stuck, .start_cycle = 10, .duration_cycles = 30})};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 10);
  const canopen::ForceTorqueSample first = hand.ft[1]->reading().sample;
  bool plant_changed = false;
  const double plant_first = hand.emulator->state().fingers[1].ft.wrench(0);
  for (int c = 0; c < 25; ++c) {
    hand.cycle_holding();
    EXPECT_EQ(hand.ft[1]->reading().sample.force_n, first.force_n);
    EXPECT_EQ(hand.ft[1]->reading().sample.torque_n_m, first.torque_n_m);
    plant_changed = plant_changed || hand.emulator->state().fingers[1].ft.wrench(0) != plant_first;
  }
  EXPECT_TRUE(plant_changed);  // the sensor's noise kept the plant's reading moving
}

TEST(EmulatorFaults, Saturate_AxisReadsItsLimitWithTheSaturationBit) {
  FaultSpec spec{.device = ft(1), .kind = FaultKind::saturate, .start_cycle = 10, .duration_cycles = 10};
  spec.axis = 2;
  EmulatorConfig config = with_fault(spec);
  config.faults.push_back({.device = tactile(1), .kind = FaultKind::saturate, .start_cycle = 10, .duration_cycles = 10});
  EmulatedHand hand{config};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 15);
  const canopen::ForceTorqueSample& s = hand.ft[1]->reading().sample;
  EXPECT_TRUE(s.status.saturated[2]);
  EXPECT_FALSE(s.status.saturated[0]);
  EXPECT_DOUBLE_EQ(std::fabs(s.force_n[2]), 32.767);  // the range limit, with the reading's sign
  EXPECT_LT(std::fabs(s.force_n[0]), 32.0);
  for (std::uint8_t t : hand.tactile[1]->reading().scan.taxels) ASSERT_EQ(t, 255);
  EXPECT_EQ(hand.ft[1]->state(), nodes::DeviceState::operational);  // saturation is no fault
}

TEST(EmulatorFaults, Bias_AddsToThePlantsReading) {
  FaultSpec spec{.device = ft(2), .kind = FaultKind::bias, .start_cycle = 10, .duration_cycles = 50};
  spec.values = {0.5, 0.0, -0.25, 0.0, 0.002, 0.0};
  EmulatedHand hand{with_fault(spec)};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 9);
  plant_sensors::FtSample sampled{};
  for (int c = 0; c < 30; ++c) {
    hand.cycle([&] {
      hand.hold_grasp();
      const auto& s = hand.ft[2]->reading().sample;
      EXPECT_NEAR(s.force_n[0], sampled.wrench(0) + 0.5, 0.5e-3 + 1e-9);
      EXPECT_NEAR(s.force_n[2], sampled.wrench(2) - 0.25, 0.5e-3 + 1e-9);
      EXPECT_NEAR(s.torque_n_m[1], sampled.wrench(4) + 0.002, 0.5e-5 + 1e-9);
    }, [&] { sampled = hand.emulator->state().fingers[2].ft; });
  }
}

TEST(EmulatorFaults, StopFollowing_TheDriveFaultsWithAFollowingError) {
  FaultSpec spec{.device = joint(0), .kind = FaultKind::stop_following, .start_cycle = 10};
  spec.joint = 1;
  EmulatedHand hand{with_fault(spec)};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  run_to(hand, 9);
  // The controller moves joint 1 of finger 0 by 1 mrad per cycle from cycle 10 on; the joint
  // stays put. The demand after n moves leads it by n mrad (plus the servo's ~0 error under the
  // grasp load), so the 0.05 rad window is crossed at the 51st move's SYNC: the RPDO of cycle
  // 9 + n is applied at SYNC 10 + n, so the fault comes at SYNC 61 (+-1 for the load).
  nodes::JointArray target = hand.grasp(0);
  std::uint64_t faulted_at = 0;
  for (int n = 1; n <= 80 && faulted_at == 0; ++n) {
    target[1] += 1e-3;
    hand.cycle([&] {
      hand.joints[0]->command_positions(target);
      hand.joints[1]->command_positions(hand.grasp(1));
      hand.joints[2]->command_positions(hand.grasp(2));
    });
    if (hand.joints[0]->state() == nodes::DeviceState::fault) faulted_at = hand.emulator->cycles();
  }
  EXPECT_GE(faulted_at, 60U);
  EXPECT_LE(faulted_at, 62U);
  EXPECT_EQ(hand.joints[0]->last_emergency().error_code, canopen::emcy_code::following_error);
  EXPECT_EQ(hand.joints[0]->last_emergency().manufacturer[0], 1);  // the joint
  // The grasp did not notice: the frozen joint held the finger where it was.
  EXPECT_LT((hand.emulator->state().object.position_m - kinematics::Vec3{0.0, 0.0, 0.56}).norm(), 1e-3);
  EXPECT_EQ(hand.joints[1]->state(), nodes::DeviceState::operational);
}

TEST(EmulatorFaults, RunTimeCommand_StartsAtTheNextSyncAndIsLogged) {
  const auto path = std::filesystem::temp_directory_path() / "handrig_emulator_events.jsonl";
  EmulatorConfig config{};
  can::VirtualBus bus;
  can::VirtualChannel master{bus, "master"}, device{bus, "emu"};
  std::array<can::Channel*, 1> channels{&device};
  {
    JsonLinesEventLog log{path};
    HandEmulator emulator{config, channels, &log};
    FaultCommand command{};
    ASSERT_TRUE(parse_fault_command("fault ft1 bias fz=0.25 for=3", command).ok);
    ASSERT_EQ(command.kind, CommandKind::fault);
    EXPECT_TRUE(emulator.apply(command, std::chrono::microseconds{0}));
    EXPECT_EQ(emulator.faults_active(), 0U);  // from the next SYNC
    can::Frame sync{.id = canopen::kSyncCobId, .len = 1};
    for (std::uint8_t k = 1; k <= 5; ++k) {
      sync.data[0] = k;
      emulator.handle(0, sync, std::chrono::microseconds{k * 1000});
      EXPECT_EQ(emulator.faults_active(), k <= 3 ? 1U : 0U) << int{k};
    }
    ASSERT_TRUE(parse_fault_command("fault tactile2 saturate", command).ok);
    EXPECT_TRUE(emulator.apply(command, std::chrono::microseconds{6000}));
    ASSERT_TRUE(parse_fault_command("clear tactile2", command).ok);
    EXPECT_TRUE(emulator.apply(command, std::chrono::microseconds{6000}));
    EXPECT_EQ(emulator.faults_pending(), 0U);
  }
  std::ifstream in{path};
  std::string started, line1, line2;
  std::getline(in, started);
  std::getline(in, line1);
  std::getline(in, line2);
  EXPECT_EQ(started, R"({"t_s":0.001000,"cycle":1,"event":"started"})");
  EXPECT_EQ(line1, R"({"t_s":0.001000,"cycle":1,"event":"fault_start","device":"ft1","fault":"bias"})");
  EXPECT_EQ(line2, R"({"t_s":0.004000,"cycle":4,"event":"fault_end","device":"ft1","fault":"bias"})");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace handrig::emulator::testing
