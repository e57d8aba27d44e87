// Faults the in-process bus injects (drop, delay, duplicate, corrupt) and malformed frames a
// rogue sender puts on the bus, against the whole hand in lockstep: each is counted and handled
// as docs/protocol.md "Proxies" says, and no reading is ever presented fresh when it is not.

#include <gtest/gtest.h>

#include "hand_fixture.hpp"

namespace handrig::nodes::testing {
namespace {

using can::FaultKind;
using can::FaultRule;

constexpr std::uint32_t kFullId = 0x7FF;
constexpr std::uint32_t kJoint0Feedback = 0x190;  // TPDO1 of node 0x10
constexpr std::uint32_t kForceTorque0Sample = 0x1A0;

can::Frame fd(std::uint32_t id, std::uint8_t len) {
  can::Frame f{};
  f.id = id;
  f.fd = true;
  f.bitrate_switch = true;
  f.len = len;
  return f;
}

class FaultInjection : public ::testing::Test {
 protected:
  void SetUp() override {
    hand.power_on();
    ASSERT_EQ(hand.bring_up(), 4);
  }
  HandOnVirtualBus hand{{.seed = 11}};
  can::VirtualChannel rogue{hand.bus, "rogue"};
};

TEST_F(FaultInjection, DroppedFeedback_ReadingStaleWithItsOldSyncCounter) {
  hand.bus.add_fault({.kind = FaultKind::drop, .id = kJoint0Feedback, .id_mask = kFullId, .max_hits = 1});
  hand.cycle_holding_zero();  // SYNC 5: the feedback is lost
  const JointReading& reading = hand.joint_proxies[0]->reading();
  EXPECT_FALSE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 4);
  EXPECT_TRUE(hand.joint_proxies[1]->reading().stamp.fresh);
  hand.cycle_holding_zero();  // SYNC 6: back
  EXPECT_TRUE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 6);
  EXPECT_EQ(hand.joint_proxies[0]->counters().cycles_without_data, 1U);
  EXPECT_EQ(hand.bus.fault_counters().dropped, 1U);
}

TEST_F(FaultInjection, DroppedSync_NodesReportTheGapAsAnEventAndStayOperational) {
  hand.bus.add_fault({.kind = FaultKind::drop, .id = canopen::kSyncCobId, .id_mask = kFullId, .max_hits = 1});
  hand.cycle_holding_zero();  // SYNC 5 never arrives: no process data at all
  for (auto& p : hand.ft_proxies) EXPECT_FALSE(p->reading().stamp.fresh);
  hand.cycle_holding_zero();  // SYNC 6: every node saw the counter jump from 4 to 6
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(hand.joint_nodes[f]->counters().sync_cycles_missed, 1U);
    const canopen::EmergencyMessage& emcy = hand.ft_proxies[f]->last_emergency();
    EXPECT_EQ(emcy.error_code, canopen::emcy_code::sync_cycle_missed);
    EXPECT_EQ(emcy.manufacturer[1], 1);  // one cycle missed
    EXPECT_EQ(emcy.error_register, 0);   // an event: no fault
    EXPECT_EQ(hand.ft_proxies[f]->state(), DeviceState::operational);
    EXPECT_TRUE(hand.ft_proxies[f]->reading().stamp.fresh);
    EXPECT_EQ(hand.ft_proxies[f]->reading().stamp.sync_counter, 6);
    // The sensor sampled at SYNCs 1..4 and 6: counters 0..4, no sample lost on the bus.
    EXPECT_EQ(hand.ft_proxies[f]->reading().sample.sample_counter, 4);
  }
  EXPECT_TRUE(hand.master->all_in(DeviceState::operational));
}

TEST_F(FaultInjection, DuplicatedFeedback_SecondCopyIgnoredReadingFresh) {
  hand.bus.add_fault({.kind = FaultKind::duplicate, .id = kJoint0Feedback, .id_mask = kFullId, .max_hits = 1});
  hand.bus.add_fault({.kind = FaultKind::duplicate, .id = kForceTorque0Sample, .id_mask = kFullId, .max_hits = 1});
  hand.cycle_holding_zero();
  EXPECT_EQ(hand.joint_proxies[0]->counters().duplicate_frames, 1U);
  EXPECT_TRUE(hand.joint_proxies[0]->reading().stamp.fresh);
  EXPECT_EQ(hand.ft_proxies[0]->counters().duplicate_frames, 1U);
  EXPECT_TRUE(hand.ft_proxies[0]->reading().stamp.fresh);
  EXPECT_EQ(hand.ft_proxies[0]->lost_samples(), 0U);
}

TEST_F(FaultInjection, DelayedFeedback_NeverPresentedAsFresh) {
  // The joint feedback of SYNC 5 is held for 1.5 ms of virtual time: it comes due when time
  // advances at the end of cycle 6 and reaches the master in cycle 7, just before cycle 7's own
  // feedback. It echoes SYNC 5, so it is late: counted, older than the reading of SYNC 6, not
  // used; cycle 7's own feedback is fresh. The positions change every cycle, so a stale reading
  // presented as fresh would show.
  hand.bus.add_fault({.kind = FaultKind::delay_time, .id = kJoint0Feedback, .id_mask = kFullId,
                      .max_hits = 1, .delay_time = std::chrono::microseconds{1500}});
  for (int c = 5; c <= 10; ++c) {
    hand.fingers[0].joints.sample.position_rad[0] = 0.001 * c;
    hand.cycle_holding_zero();
    const JointReading& reading = hand.joint_proxies[0]->reading();
    EXPECT_EQ(reading.stamp.fresh, c != 5) << "cycle " << c;
    if (reading.stamp.fresh) {
      EXPECT_DOUBLE_EQ(reading.feedback.position_rad[0], 0.001 * c) << "cycle " << c;
      EXPECT_EQ(reading.stamp.sync_counter, c);
    }
  }
  EXPECT_EQ(hand.joint_proxies[0]->counters().late_frames, 1U);
  EXPECT_EQ(hand.joint_proxies[0]->counters().ambiguous_cycles, 0U);
  EXPECT_EQ(hand.bus.fault_counters().delayed_by_time, 1U);
}

TEST_F(FaultInjection, LateFeedbackAloneInTheNextCycle_KeptButNotFreshWithItsOwnStamp) {
  // The problem the SYNC counter echo solves: the feedback of SYNC 5 is held 0.5 ms, so it
  // arrives after SYNC 6, and SYNC 6's own feedback is lost. Alone in cycle 6, it used to pass
  // for cycle 6's data; now its echo says 5.
  hand.bus.add_fault({.kind = FaultKind::delay_time, .id = kJoint0Feedback, .id_mask = kFullId,
                      .max_hits = 1, .delay_time = std::chrono::microseconds{500}});
  hand.bus.add_fault({.kind = FaultKind::drop, .id = kJoint0Feedback, .id_mask = kFullId, .max_hits = 1});
  const JointReading& reading = hand.joint_proxies[0]->reading();
  hand.fingers[0].joints.sample.position_rad[0] = 0.005;
  hand.cycle_holding_zero();  // SYNC 5: its feedback held
  EXPECT_FALSE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 4);
  hand.fingers[0].joints.sample.position_rad[0] = 0.006;
  hand.cycle_holding_zero();  // SYNC 6: the held feedback of 5 arrives, 6's is dropped
  EXPECT_FALSE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 5);  // newer than what the proxy had: values kept
  EXPECT_DOUBLE_EQ(reading.feedback.position_rad[0], 0.005);
  EXPECT_EQ(hand.joint_proxies[0]->sync_age_cycles(reading.stamp.sync_counter), 1U);
  EXPECT_EQ(hand.joint_proxies[0]->counters().late_frames, 1U);
  EXPECT_EQ(hand.joint_proxies[0]->counters().ambiguous_cycles, 0U);
  hand.fingers[0].joints.sample.position_rad[0] = 0.007;
  hand.cycle_holding_zero();  // SYNC 7: on time again
  EXPECT_TRUE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 7);
  EXPECT_DOUBLE_EQ(reading.feedback.position_rad[0], 0.007);
  // Cycle 5 had nothing and cycle 6 only a late frame: neither had data answering its SYNC.
  EXPECT_EQ(hand.joint_proxies[0]->counters().cycles_without_data, 2U);
  EXPECT_EQ(hand.joint_proxies[0]->state(), DeviceState::operational);
}

TEST_F(FaultInjection, LateFeedbackThenTheOnTimeOne_SameCycle_OnTimeUsed) {
  // Held 0.5 ms, the feedback of SYNC 5 reaches the master in cycle 6 just before cycle 6's own:
  // two different frames in one cycle, which the echoes tell apart.
  hand.bus.add_fault({.kind = FaultKind::delay_time, .id = kJoint0Feedback, .id_mask = kFullId,
                      .max_hits = 1, .delay_time = std::chrono::microseconds{500}});
  const JointReading& reading = hand.joint_proxies[0]->reading();
  hand.fingers[0].joints.sample.position_rad[0] = 0.005;
  hand.cycle_holding_zero();  // SYNC 5: held
  hand.fingers[0].joints.sample.position_rad[0] = 0.006;
  hand.cycle_holding_zero();  // SYNC 6: late 5, then 6
  EXPECT_TRUE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 6);
  EXPECT_DOUBLE_EQ(reading.feedback.position_rad[0], 0.006);
  EXPECT_EQ(hand.joint_proxies[0]->counters().late_frames, 1U);
  EXPECT_EQ(hand.joint_proxies[0]->counters().ambiguous_cycles, 0U);
  EXPECT_EQ(hand.joint_proxies[0]->counters().cycles_without_data, 1U);  // cycle 5 only
  EXPECT_EQ(hand.bus.fault_counters().delayed_by_time, 1U);
}

TEST_F(FaultInjection, OnTimeFeedbackThenALateCopy_SameCycle_OnTimeKept) {
  // The other order: cycle 6's own feedback first, then (sent by a rogue after the node) a
  // feedback echoing SYNC 5 with other positions. The on-time one stays.
  hand.fingers[0].joints.sample.position_rad[0] = 0.006;
  hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_positions({}); },
             [&] {
               // docs/handrig.dbc JointFeedback_J0: statusword 0x0237, mode 8, SyncCounter 4
               // (the SYNC before this cycle's 5), q0 = 0.25 rad = 250000 urad = 0x0003D090.
               can::Frame late = fd(kJoint0Feedback, 64);
               late.data[0] = 0x37;
               late.data[1] = 0x02;
               late.data[2] = 0x08;
               late.data[3] = 0x04;
               late.data[4] = 0x90;
               late.data[5] = 0xD0;
               late.data[6] = 0x03;
               ASSERT_FALSE(rogue.send(late));
             });
  const JointReading& reading = hand.joint_proxies[0]->reading();
  EXPECT_TRUE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 5);
  EXPECT_DOUBLE_EQ(reading.feedback.position_rad[0], 0.006);
  EXPECT_EQ(hand.joint_proxies[0]->counters().late_frames, 1U);
  EXPECT_EQ(hand.joint_proxies[0]->counters().ambiguous_cycles, 0U);
}

TEST_F(FaultInjection, DelayedForceTorqueSample_EchoTellsLateFromNew) {
  // Delayed by 1.5 ms of virtual time: the sample of SYNC 5 (counter 4) arrives in cycle 7,
  // after sample 5 was accepted in cycle 6. It echoes SYNC 5: late, and older than the reading,
  // so not used.
  hand.bus.add_fault({.kind = FaultKind::delay_time, .id = kForceTorque0Sample, .id_mask = kFullId,
                      .max_hits = 1, .delay_time = std::chrono::microseconds{1500}});
  hand.cycle_holding_zero();  // SYNC 5: sample 4 held
  EXPECT_FALSE(hand.ft_proxies[0]->reading().stamp.fresh);
  hand.cycle_holding_zero();  // SYNC 6: sample 5 arrives
  hand.cycle_holding_zero();  // SYNC 7: sample 6, and the held sample 4 comes due
  const ForceTorqueReading& reading = hand.ft_proxies[0]->reading();
  EXPECT_EQ(reading.sample.sample_counter, 6);
  EXPECT_TRUE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 7);
  EXPECT_EQ(hand.ft_proxies[0]->counters().late_frames, 1U);
  EXPECT_EQ(hand.ft_proxies[0]->counters().stale_frames, 0U);
  EXPECT_EQ(hand.ft_proxies[0]->counters().ambiguous_cycles, 0U);
  // When sample 5 came after 3, sample 4 was counted lost (it was, for the cycle it belonged to).
  EXPECT_EQ(hand.ft_proxies[0]->lost_samples(), 1U);
}

TEST_F(FaultInjection, LateForceTorqueSampleThenTheOnTimeOne_SameCycle_OnTimeUsed) {
  // Held 0.5 ms: sample 4 (SYNC 5) reaches the master in cycle 6 just before sample 5 (SYNC 6).
  hand.bus.add_fault({.kind = FaultKind::delay_time, .id = kForceTorque0Sample, .id_mask = kFullId,
                      .max_hits = 1, .delay_time = std::chrono::microseconds{500}});
  hand.cycle_holding_zero();  // SYNC 5: held
  EXPECT_FALSE(hand.ft_proxies[0]->reading().stamp.fresh);
  hand.cycle_holding_zero();  // SYNC 6
  const ForceTorqueReading& reading = hand.ft_proxies[0]->reading();
  EXPECT_TRUE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 6);
  EXPECT_EQ(reading.sample.sample_counter, 5);
  EXPECT_EQ(hand.ft_proxies[0]->counters().late_frames, 1U);
  EXPECT_EQ(hand.ft_proxies[0]->counters().ambiguous_cycles, 0U);
  EXPECT_EQ(hand.ft_proxies[0]->lost_samples(), 0U);  // sample 4 arrived, late
}

TEST_F(FaultInjection, DelayedTactileLastFrame_ScanCompletesLateNotFresh) {
  // The hand's first scan was read at SYNC 1 and completed in cycle 5 (bring-up took 4 cycles,
  // cycle 5 is below). The second is read at SYNC 11; its frame 4, due in cycle 15, is held 1 ms
  // and completes the scan in cycle 16: late, kept (it is the newest scan), not fresh.
  constexpr std::uint32_t kTactile0 = 0x1B0;
  for (int c = 5; c <= 14; ++c) hand.cycle_holding_zero();
  const TactileReading& reading = hand.tactile_proxies[0]->reading();
  EXPECT_EQ(reading.stamp.sync_counter, 1);
  hand.bus.add_fault({.kind = FaultKind::delay_time, .id = kTactile0, .id_mask = kFullId,
                      .max_hits = 1, .delay_time = std::chrono::microseconds{1000}});
  hand.cycle_holding_zero();  // cycle 15: frame 4 held
  EXPECT_EQ(hand.tactile_proxies[0]->scans_completed(), 1U);
  EXPECT_TRUE(hand.tactile_proxies[1]->reading().stamp.fresh);  // the other fingers on time
  EXPECT_EQ(hand.tactile_proxies[1]->reading().stamp.sync_counter, 11);
  hand.cycle_holding_zero();  // cycle 16: it arrives
  EXPECT_EQ(hand.tactile_proxies[0]->scans_completed(), 2U);
  EXPECT_EQ(reading.scan.scan_counter, 1);
  EXPECT_EQ(reading.stamp.sync_counter, 11);
  EXPECT_FALSE(reading.stamp.fresh);
  EXPECT_EQ(hand.tactile_proxies[0]->sync_age_cycles(reading.stamp.sync_counter), 5U);
  EXPECT_EQ(hand.tactile_proxies[0]->counters().late_frames, 1U);
}

TEST_F(FaultInjection, CorruptedLength_CountedDroppedAndReported) {
  hand.bus.add_fault({.kind = FaultKind::corrupt_length, .id = kJoint0Feedback, .id_mask = kFullId, .max_hits = 1});
  hand.cycle_holding_zero();
  EXPECT_EQ(hand.joint_proxies[0]->counters().malformed_frames, 1U);
  EXPECT_FALSE(hand.joint_proxies[0]->reading().stamp.fresh);
  EXPECT_EQ(hand.sink.reports, 1);
  EXPECT_EQ(hand.sink.last.cob_id, kJoint0Feedback);
  EXPECT_EQ(hand.sink.last.reason, canopen::CodecStatus::wrong_length);
}

TEST_F(FaultInjection, CorruptedPayloads_EveryFrameAccountedForAndNoCrash) {
  // Random bit flips in F/T samples: a flip may give a reserved count or status bit (dropped as
  // malformed), a sample counter that looks old or far ahead, a SYNC counter echo of another
  // cycle (late), or a plausible wrong value; the last only a real bus's CRC can catch. Each
  // sample is accounted for exactly once.
  hand.bus.add_fault({.kind = FaultKind::corrupt_payload, .id = kForceTorque0Sample, .id_mask = kFullId,
                      .probability_ppm = 300'000});
  const ProxyCounters before = hand.ft_proxies[0]->counters();
  for (int c = 0; c < 200; ++c) hand.cycle_holding_zero();
  const ProxyCounters& after = hand.ft_proxies[0]->counters();
  const std::uint64_t handled = (after.frames_accepted - before.frames_accepted) +
                                (after.malformed_frames - before.malformed_frames) +
                                (after.duplicate_frames - before.duplicate_frames) +
                                (after.stale_frames - before.stale_frames) +
                                (after.late_frames - before.late_frames) +
                                (after.ambiguous_cycles - before.ambiguous_cycles);
  EXPECT_GT(hand.bus.fault_counters().corrupted_payload, 30U);
  // Heartbeats (2 in 200 ms) are accepted frames too.
  EXPECT_EQ(handled, 200U + 2U);
}

// ---- Malformed frames from a rogue sender -------------------------------------------------

TEST_F(FaultInjection, MalformedFrames_CountedDroppedReadingUntouched) {
  hand.fingers[0].joints.sample.position_rad[0] = 0.5;
  hand.cycle_holding_zero();
  ASSERT_DOUBLE_EQ(hand.joint_proxies[0]->reading().feedback.position_rad[0], 0.5);
  hand.fingers[0].joints.sample.position_rad[0] = 0.25;
  // The real feedback is dropped; the rogue's frames are all the master gets from node 0x10.
  hand.bus.add_fault({.kind = FaultKind::drop, .id = kJoint0Feedback, .id_mask = kFullId, .max_hits = 1});
  hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_positions({}); },
             [&] {
               can::Frame frame = fd(kJoint0Feedback, 48);  // wrong DLC
               ASSERT_FALSE(rogue.send(frame));
               can::Frame out_of_range{};
               // A valid feedback of 0.25 rad whose statusword matches no CiA 402 state.
               canopen::JointFeedback feedback{.statusword = 0x0001};
               feedback.position_rad[0] = 0.25;
               ASSERT_EQ(canopen::encode_joint_feedback(canopen::joint_controller_node(0), feedback, out_of_range),
                         canopen::CodecStatus::ok);
               ASSERT_FALSE(rogue.send(out_of_range));
               // Position count 10'000'001: one beyond +10 rad.
               can::Frame beyond = fd(kJoint0Feedback, 64);
               beyond.data[0] = 0x37;
               beyond.data[1] = 0x02;
               const std::uint32_t counts = 10'000'001;
               for (std::size_t b = 0; b < 4; ++b) beyond.data[4 + b] = static_cast<std::uint8_t>(counts >> (8 * b));
               ASSERT_FALSE(rogue.send(beyond));
               ASSERT_FALSE(rogue.send(fd(0x290, 64)));  // TPDO2 of node 0x10: not in the profile
               can::Frame classic = fd(kJoint0Feedback, 8);
               classic.fd = false;
               classic.bitrate_switch = false;
               ASSERT_FALSE(rogue.send(classic));  // classic where FD is specified
               can::Frame heartbeat{};
               heartbeat.id = 0x710;
               heartbeat.len = 2;  // heartbeat with 2 bytes
               ASSERT_FALSE(rogue.send(heartbeat));
             });
  const ProxyCounters& counters = hand.joint_proxies[0]->counters();
  EXPECT_EQ(counters.malformed_frames, 5U);
  EXPECT_EQ(counters.unknown_frames, 1U);
  EXPECT_EQ(hand.sink.reports, 6);
  const JointReading& reading = hand.joint_proxies[0]->reading();
  EXPECT_FALSE(reading.stamp.fresh);
  EXPECT_EQ(reading.stamp.sync_counter, 5);
  EXPECT_DOUBLE_EQ(reading.feedback.position_rad[0], 0.5);  // not the rogue's 0.25
  EXPECT_EQ(hand.joint_proxies[0]->state(), DeviceState::operational);
}

TEST_F(FaultInjection, MalformedCommandsToTheNode_CountedAndReportedByEmcy) {
  // A joint command of 16 bytes (32 specified) and one with a target of 10.000001 rad.
  hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_positions({}); },
             [&] {
               ASSERT_FALSE(rogue.send(fd(0x211, 16)));
               can::Frame beyond = fd(0x211, 32);
               beyond.data[0] = 0x0F;
               beyond.data[2] = 8;
               const std::uint32_t counts = 10'000'001;
               for (std::size_t b = 0; b < 4; ++b) beyond.data[4 + b] = static_cast<std::uint8_t>(counts >> (8 * b));
               ASSERT_FALSE(rogue.send(beyond));
             });
  hand.bus.deliver();
  hand.step_nodes();
  hand.bus.deliver();
  hand.master->receive(hand.now, hand.master_channel);
  EXPECT_EQ(hand.joint_nodes[1]->counters().malformed_frames, 2U);
  EXPECT_EQ(hand.joint_proxies[1]->counters().emergencies, 2U);
  EXPECT_EQ(hand.joint_proxies[1]->last_emergency().error_code, canopen::emcy_code::setpoint_out_of_range);
  EXPECT_EQ(hand.joint_nodes[1]->drive_state(), canopen::DriveState::operation_enabled);
}

}  // namespace
}  // namespace handrig::nodes::testing
