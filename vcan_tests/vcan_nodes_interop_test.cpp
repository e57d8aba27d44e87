// Device nodes and proxies against independent CAN software on a real bus: canplayer (can-utils)
// replays a candump log of a recorded session into the proxies, and python-can brings a device
// node up with NMT, sends SYNC and reads its TPDOs.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "hand_fixture.hpp"
#include "handrig/can/candump.hpp"
#include "handrig/can/socketcan_channel.hpp"
#include "node_lockstep.hpp"

#if !defined(HANDRIG_PYTHON_CAN_NODE_BRINGUP_PY)
#error "HANDRIG_PYTHON_CAN_NODE_BRINGUP_PY must name vcan_tests/python_can_node_bringup.py"
#endif

namespace handrig::nodes::vcan_test {
namespace {

using can::SocketCanChannel;
using can::vcan_test::bus_interface;
using can::vcan_test::read_lines;
using can::vcan_test::scratch_path;
using can::vcan_test::spawn;
using can::vcan_test::wait_exit_status;
using can::vcan_test::wait_for_receivers;
using can::vcan_test::registered_receivers;

class NodesInterop : public ::testing::Test {
 protected:
  void SetUp() override {
    iface = bus_interface();
    ASSERT_FALSE(iface.empty());
    scratch = scratch_path(::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(scratch);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(scratch);
  }
  std::string iface{};
  std::string scratch{};
};

/// Joint j of finger f in recorded cycle c (1-based) stands at 0.01 * c + 0.001 * j - 0.1 * f rad.
double recorded_position(int cycle, std::size_t finger, std::size_t joint) {
  return 0.01 * cycle + 0.001 * static_cast<double>(joint) - 0.1 * static_cast<double>(finger);
}

/// Records a session of the whole hand on the in-process bus (power-on, bring-up, 20 cycles) as a
/// candump log for `iface`, plus one malformed frame at the end. Returns the number of lines.
std::size_t record_session(const std::string& path, const std::string& iface) {
  testing::HandOnVirtualBus hand;
  can::VirtualChannel tap{hand.bus, "tap", {.receive_queue_capacity = 1024}};
  std::ofstream log{path};
  std::size_t lines = 0;
  std::int64_t last_ns = 0;
  auto drain = [&] {
    can::Received r{};
    while (!tap.receive(r, std::chrono::nanoseconds{0})) {
      log << can::to_candump_line(r.timestamp_ns, iface, r.frame) << '\n';
      last_ns = r.timestamp_ns;
      ++lines;
    }
  };
  hand.power_on();
  drain();
  for (auto& p : hand.joint_proxies) p->enable();
  for (auto& p : hand.ft_proxies) p->enable();
  for (auto& p : hand.tactile_proxies) p->enable();
  for (int cycle = 1; cycle <= 24; ++cycle) {
    for (std::size_t f = 0; f < testing::kFingers; ++f) {
      for (std::size_t j = 0; j < canopen::kJointsPerFinger; ++j) {
        hand.fingers[f].joints.sample.position_rad[j] = recorded_position(cycle, f, j);
      }
      hand.fingers[f].force_torque.reading.force_n[2] = 0.5 * static_cast<double>(f + 1);
    }
    hand.cycle([&] { for (auto& p : hand.joint_proxies) p->command_positions({}); });
    drain();
  }
  EXPECT_TRUE(hand.master->all_in(DeviceState::operational));
  // A joint feedback of 48 bytes (64 specified): must be counted and dropped by the replay's reader.
  can::Frame bad{};
  bad.id = 0x190;
  bad.fd = true;
  bad.bitrate_switch = true;
  bad.len = 48;
  log << can::to_candump_line(last_ns + 1000, iface, bad) << '\n';
  return lines + 1;
}

TEST_F(NodesInterop, CanplayerReplaysARecordedSession_IntoTheProxies) {
  const std::string log_path = scratch + "/session.log";
  const std::size_t lines = record_session(log_path, iface);
  ASSERT_GT(lines, 100U);

  // The proxies judge heartbeats and freshness by the time they are given. That is the log's
  // own time (canplayer sends the frames of one interface in the log's order, so the i-th frame
  // received is the log's i-th line), not the receive time: User-Mode Linux stretches a replay's
  // wall-clock gaps past the heartbeat timeouts.
  std::vector<std::chrono::microseconds> log_time;
  for (const std::string& line : read_lines(log_path)) {
    const can::CandumpParseResult parsed = can::parse_candump_line(line);
    ASSERT_TRUE(parsed.ok) << parsed.error;
    log_time.emplace_back(parsed.record.timestamp_ns / 1000);
  }
  ASSERT_EQ(log_time.size(), lines);

  SocketCanChannel channel{iface, {.fd = true}};
  ControllerSide controller;  // listen-only: it never begins a cycle, the log's SYNCs do
  const pid_t player = spawn({"canplayer", "-I", log_path});
  ASSERT_GT(player, 0);
  std::size_t received = 0;
  std::chrono::microseconds last{0};
  can::Received r{};
  while (received < lines) {
    ASSERT_FALSE(channel.receive(r, kGuard)) << "only " << received << " of " << lines << " frames replayed";
    if (r.kind != can::Received::Kind::frame) continue;
    last = log_time[received];
    ++received;
    controller.master->dispatch(r.frame, last);
  }
  controller.master->poll(last);
  EXPECT_EQ(wait_exit_status(player), 0);

  EXPECT_EQ(controller.master->counters().syncs_observed, 24U);
  EXPECT_EQ(controller.master->last_sync_counter(), 24);
  EXPECT_TRUE(controller.master->all_in(DeviceState::operational));
  for (std::size_t f = 0; f < kFingers; ++f) {
    const JointReading& joint = controller.joints[f]->reading();
    EXPECT_TRUE(joint.stamp.fresh);
    EXPECT_EQ(joint.stamp.sync_counter, 24);
    for (std::size_t j = 0; j < canopen::kJointsPerFinger; ++j) {
      EXPECT_NEAR(joint.feedback.position_rad[j], recorded_position(24, f, j), 0.5e-6);
    }
    EXPECT_EQ(controller.joints[f]->drive_state(), canopen::DriveState::operation_enabled);
    const ForceTorqueReading& ft = controller.force_torque[f]->reading();
    EXPECT_DOUBLE_EQ(ft.sample.force_n[2], 0.5 * static_cast<double>(f + 1));
    EXPECT_EQ(ft.sample.sample_counter, 23);  // samples 0..23 at SYNCs 1..24
    EXPECT_TRUE(ft.stamp.fresh);
    EXPECT_EQ(ft.stamp.sync_counter, 24);
    EXPECT_EQ(controller.force_torque[f]->lost_samples(), 0U);
    // Scans read at SYNCs 1 and 11 completed at 5 and 15; the one of SYNC 21 is still partial.
    EXPECT_EQ(controller.tactile[f]->scans_completed(), 2U);
    EXPECT_EQ(controller.tactile[f]->reading().stamp.sync_counter, 11);
    // Every TPDO of the log echoes the SYNC it followed: nothing is late.
    EXPECT_EQ(controller.joints[f]->counters().late_frames, 0U);
    EXPECT_EQ(controller.force_torque[f]->counters().late_frames, 0U);
    EXPECT_EQ(controller.tactile[f]->counters().late_frames, 0U);
  }
  EXPECT_EQ(controller.joints[0]->counters().malformed_frames, 1U);
  EXPECT_EQ(controller.sink.reports, 1);
}

TEST_F(NodesInterop, PythonCan_BringsAJointNodeUpAndReadsItsTpdos) {
  SocketCanChannel channel{iface, {.fd = true}};
  testing::ScriptedJoints joints;
  joints.sample.position_rad[0] = 0.123456;
  joints.sample.position_rad[5] = -0.654321;
  joints.sample.following_error_rad[0] = 0.0002;
  JointControllerNode node{{.node = {.node = canopen::joint_controller_node(0)}}, joints};

  const std::string out_path = scratch + "/python.txt";
  const int baseline = registered_receivers(iface);
  const pid_t python = spawn({"/usr/bin/python3", HANDRIG_PYTHON_CAN_NODE_BRINGUP_PY, iface, "0x10"}, out_path);
  ASSERT_GT(python, 0);
  ASSERT_TRUE(wait_for_receivers(iface, baseline, python));
  node.poll(steady_now(), channel);  // boot-up message, now that python listens
  can::Received r{};
  while (node.nmt_state() != canopen::NmtState::stopped) {
    ASSERT_FALSE(channel.receive(r, kGuard)) << "python-can went silent (python3-can for /usr/bin/python3?)";
    if (r.kind == can::Received::Kind::frame) node.handle(r.frame, steady_now(), channel);
    node.poll(steady_now(), channel);
  }
  ASSERT_EQ(wait_exit_status(python), 0);
  const std::vector<std::string> lines = read_lines(out_path);
  // 0.123456 rad = 123456 urad; -0.654321 rad = -654321 urad; 0.0002 rad = 20 x 10 urad.
  // Statuswords: switch on disabled 0x0240 at SYNC 1; the shutdown sent after it is applied at
  // SYNC 2: ready to switch on 0x0231, and it stays there at SYNC 3. Each echoes its SYNC's counter.
  const std::vector<std::string> expected{
      "bootup len 1 state 0x00",
      "sync 1 fd 1 brs 1 len 64 statusword 0x0240 mode 0 sync_counter 1 position0_urad 123456 position5_urad -654321 following_error0_10urad 20",
      "sync 2 fd 1 brs 1 len 64 statusword 0x0231 mode 0 sync_counter 2 position0_urad 123456 position5_urad -654321 following_error0_10urad 20",
      "sync 3 fd 1 brs 1 len 64 statusword 0x0231 mode 0 sync_counter 3 position0_urad 123456 position5_urad -654321 following_error0_10urad 20",
  };
  EXPECT_EQ(lines, expected);
  EXPECT_EQ(node.drive_state(), canopen::DriveState::ready_to_switch_on);
  EXPECT_EQ(node.counters().malformed_frames, 0U);
}

}  // namespace
}  // namespace handrig::nodes::vcan_test
