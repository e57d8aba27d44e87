// `rig emulate` as its own process on a real SocketCAN bus (vcan, natively or under User-Mode
// Linux), with this test process as the controller (BusMaster + the 9 proxies of drivers/nodes),
// in lockstep: the controller's time is its SYNC count (1 ms a cycle), each side waits for the
// frames it needs, nothing sleeps. Checks bring-up, the process data of every cycle against the
// hand's description (the grasp's joint positions from solve_grasp, each fingertip carrying a
// third of the sphere's weight), a bias fault from the configuration, and prints the SYNC rate.
//
// HANDRIG_TEST_EMULATOR_CYCLES sets the number of SYNCs (default 500).

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "handrig/can/socketcan_channel.hpp"
#include "handrig/hand_description/hand_model.hpp"
#include "node_lockstep.hpp"

namespace handrig::nodes::vcan_test {
namespace {

using can::SocketCanChannel;
using can::vcan_test::bus_interface;
using can::vcan_test::wait_exit_status;

constexpr double kWeightN = 0.6 * 9.81;

int cycles_to_run() {
  const char* v = std::getenv("HANDRIG_TEST_EMULATOR_CYCLES");
  const int n = v != nullptr ? std::atoi(v) : 500;
  return n >= 300 ? n : 300;
}

/// The emulator's configuration: the default equator grasp, and finger 1's F/T sensor biased by
/// +0.5 N along its z from SYNC 200 for 50 SYNCs.
std::filesystem::path write_config(const std::string& iface) {
  const auto path = std::filesystem::temp_directory_path() / "handrig_vcan_emulator.yaml";
  std::ofstream out{path};
  out << "time: {mode: lockstep, sync_period_s: 0.001}\n"
      << "bus: {layout: one_bus, interfaces: [" << iface << "]}\n"
      << "faults:\n  schedule:\n"
      << "    - {device: ft1, kind: bias, start_cycle: 200, duration_cycles: 50, force_n: [0, 0, 0.5]}\n";
  return path;
}

/// Starts `rig emulate`; `cycles` 0 runs until a signal; `control` a FIFO for fault commands or
/// empty (stdin, here /dev/null).
pid_t start_emulator(const std::filesystem::path& config, const std::string& iface, int cycles,
                     const std::filesystem::path& events, const std::string& control = "-") {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int null_fd = ::open("/dev/null", O_RDONLY);
  if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);  // no run-time commands on stdin: it ends at once
  const std::string cycles_text = std::to_string(cycles);
  ::execl(HANDRIG_RIG_EXE, HANDRIG_RIG_EXE, "emulate", config.c_str(), "--iface", iface.c_str(), "--lockstep",
          "--cycles", cycles_text.c_str(), "--events", events.c_str(), "--control", control.c_str(),
          static_cast<char*>(nullptr));
  std::perror("execl rig");
  ::_exit(127);
}

/// Receives and dispatches, at virtual time `now`, until `done()` (false on the guard).
template <typename Done>
bool receive_until(ControllerSide& controller, can::Channel& channel, std::chrono::microseconds now, Done&& done) {
  can::Received r{};
  while (!done()) {
    if (channel.receive(r, kGuard)) return false;
    if (r.kind == can::Received::Kind::frame) controller.master->dispatch(r.frame, now);
  }
  controller.master->poll(now);
  return true;
}

TEST(EmulatorOnVcan, RigEmulateProcess_BringUpAndProcessDataInLockstep) {
  const std::string iface = bus_interface();
  ASSERT_FALSE(iface.empty());
  const int kCycles = cycles_to_run();
  const auto config = write_config(iface);
  const auto events = std::filesystem::temp_directory_path() / "handrig_vcan_emulator_events.jsonl";

  // The hand's description, independently of the emulator: where the default grasp puts the joints.
  const hand_description::HandModel model = hand_description::make_hand_model(hand_description::HandGeometry{});
  const auto& angles = hand_description::HandGeometry{}.base_angles_rad;
  const auto grasp = hand_description::solve_grasp(model, kinematics::Vec3{0.0, 0.0, 0.56}, 0.122, 0.02,
                                       {hand_description::ContactSite{angles[0], 0.0}, hand_description::ContactSite{angles[1], 0.0},
                                        hand_description::ContactSite{angles[2], 0.0}},
                                       0.5e-3);
  std::array<JointArray, kFingers> hold{};
  for (std::size_t f = 0; f < kFingers; ++f) {
    for (std::size_t j = 0; j < 6; ++j) hold[f][j] = grasp[f](static_cast<int>(j));
  }

  SocketCanChannel channel{iface, {.fd = true, .receive_buffer_bytes = 1 << 20}};  // bound before the emulator boots
  const pid_t emulator = start_emulator(config, iface, kCycles, events);
  ASSERT_GT(emulator, 0);

  ControllerSide controller;
  std::chrono::microseconds now{0};
  ASSERT_TRUE(receive_until(controller, channel, now, [&] {
    return controller.master->all_in(DeviceState::pre_operational);
  })) << "no boot-up from rig emulate";
  controller.enable_all();

  int operational_from = 0;
  std::array<double, kFingers> weight_share_sum{};
  int weight_samples = 0;
  double fz_before = 0.0, fz_during = 0.0;
  int n_before = 0, n_during = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int cycle = 1; cycle <= kCycles; ++cycle) {
    now = std::chrono::milliseconds{cycle};
    controller.master->begin_cycle(now, channel);
    // A scan's frame 4 comes after SYNC 5, 15, 25, ... (scans read at 1, 11, 21, ...).
    const bool scan_due = cycle % 10 == 5;
    std::array<std::uint64_t, kFingers> scans{};
    for (std::size_t f = 0; f < kFingers; ++f) scans[f] = controller.tactile[f]->scans_completed();
    ASSERT_TRUE(receive_until(controller, channel, now, [&] {
      if (!controller.cycle_data_complete()) return false;
      if (!scan_due) return true;
      for (std::size_t f = 0; f < kFingers; ++f) {
        if (controller.tactile[f]->scans_completed() == scans[f]) return false;
      }
      return true;
    })) << "cycle " << cycle;
    if (operational_from == 0 && controller.master->all_in(DeviceState::operational)) operational_from = cycle;
    for (std::size_t f = 0; f < kFingers; ++f) {
      const JointReading& joint = controller.joints[f]->reading();
      ASSERT_EQ(joint.stamp.sync_counter, controller.master->last_sync_counter()) << "cycle " << cycle;
      // The joints hold the grasp (the fingers yield ~1e-4 rad under the contact load).
      for (std::size_t j = 0; j < 6; ++j) ASSERT_NEAR(joint.feedback.position_rad[j], hold[f][j], 1e-3) << cycle;
      const ForceTorqueReading& ft = controller.force_torque[f]->reading();
      ASSERT_EQ(ft.sample.sample_counter, static_cast<std::uint16_t>(cycle - 1));
      // In W each fingertip is pushed down by a third of the weight: rotate the sensor-frame
      // force by the sensor's pose from the joint feedback.
      hand_description::FingerJoints q{};
      for (std::size_t j = 0; j < 6; ++j) q(static_cast<int>(j)) = joint.feedback.position_rad[j];
      const kinematics::Se3 sensor_w = hand_description::fingertip_pose_w(model[f], q) * model[f].tip_to_sensor;
      const kinematics::Vec3 force_s{ft.sample.force_n[0], ft.sample.force_n[1], ft.sample.force_n[2]};
      const bool biased = f == 1 && cycle >= 200 && cycle < 250;
      if (cycle > 100 && !biased) {
        weight_share_sum[f] += (sensor_w.rotation * force_s).z();
        if (f == 0) ++weight_samples;
      }
      if (f == 1 && cycle >= 150 && cycle < 200) {
        fz_before += ft.sample.force_n[2];
        ++n_before;
      }
      if (biased) {
        fz_during += ft.sample.force_n[2];
        ++n_during;
      }
    }
    for (std::size_t f = 0; f < kFingers; ++f) {
      if (controller.joints[f]->state() == DeviceState::operational) controller.joints[f]->command_positions(hold[f]);
    }
    controller.master->end_cycle(now, channel);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(wait_exit_status(emulator), 0);

  EXPECT_EQ(operational_from, 4);
  EXPECT_TRUE(controller.master->all_in(DeviceState::operational));
  for (std::size_t f = 0; f < kFingers; ++f) {
    // The mean over hundreds of samples: the sensor's noise (0.02 N) averages out.
    EXPECT_NEAR(weight_share_sum[f] / (f == 1 ? weight_samples - 50 : weight_samples), -kWeightN / 3.0, 0.02)
        << "finger " << f;
    EXPECT_EQ(controller.force_torque[f]->lost_samples(), 0U);
    EXPECT_EQ(controller.joints[f]->counters().cycles_without_data, 0U);
    EXPECT_EQ(controller.joints[f]->counters().emergencies, 0U);
    EXPECT_EQ(controller.tactile[f]->scans_completed(), static_cast<std::uint64_t>((kCycles - 5) / 10 + 1));
    EXPECT_EQ(controller.tactile[f]->scans_incomplete(), 0U);
  }
  EXPECT_NEAR(fz_during / n_during - fz_before / n_before, 0.5, 0.02);
  EXPECT_EQ(controller.sink.reports, 0);
  EXPECT_EQ(controller.master->counters().frames_unclaimed, 0U);

  std::ifstream in{events};
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(R"("cycle":200,"event":"fault_start","device":"ft1","fault":"bias")"), std::string::npos)
      << text.str();
  EXPECT_NE(text.str().find(R"("cycle":250,"event":"fault_end","device":"ft1","fault":"bias")"), std::string::npos);

  std::printf("rig emulate over %s (%s): %d lockstep SYNCs in %.3f s = %.0f SYNCs/s (%.1fx real time at 1 ms)\n",
              iface.c_str(), std::getenv("HANDRIG_VCAN_VIA") != nullptr ? std::getenv("HANDRIG_VCAN_VIA") : "?",
              kCycles, seconds, kCycles / seconds, kCycles * 1e-3 / seconds);
  std::filesystem::remove(config);
  std::filesystem::remove(events);
}

TEST(EmulatorOnVcan, RigEmulateProcess_FaultCommandFromAFifoThenStopsOnSigterm) {
  const std::string iface = bus_interface();
  ASSERT_FALSE(iface.empty());
  const auto dir = std::filesystem::temp_directory_path();
  const auto config = dir / "handrig_vcan_emulator_plain.yaml";
  {
    std::ofstream out{config};
    out << "time: {mode: lockstep}\n";
  }
  const auto events = dir / "handrig_vcan_emulator_events2.jsonl";
  const auto fifo = dir / "handrig_vcan_emulator_control";
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);

  SocketCanChannel channel{iface, {.fd = true, .receive_buffer_bytes = 1 << 20}};
  const pid_t emulator = start_emulator(config, iface, 0, events, fifo.string());
  ASSERT_GT(emulator, 0);
  ControllerSide controller;
  std::chrono::microseconds now{0};
  ASSERT_TRUE(receive_until(controller, channel, now, [&] {
    return controller.master->all_in(DeviceState::pre_operational);
  }));
  controller.enable_all();
  // The commands go in once the hand is up; the emulator applies them at its next SYNC.
  bool sent = false;
  int seen_at = 0;
  for (int cycle = 1; cycle <= 2000 && seen_at == 0; ++cycle) {
    now = std::chrono::milliseconds{cycle};
    controller.master->begin_cycle(now, channel);
    ASSERT_TRUE(receive_until(controller, channel, now, [&] { return controller.cycle_data_complete(); })) << cycle;
    if (cycle == 10) {
      const int fd = ::open(fifo.c_str(), O_WRONLY);
      ASSERT_GE(fd, 0);
      const std::string line = "fault ft0 stuck fx=0 fy=0 fz=1.25 tx=0 ty=0 tz=0\nfault ft7 melt\n";
      ASSERT_EQ(::write(fd, line.data(), line.size()), static_cast<ssize_t>(line.size()));
      ::close(fd);
      sent = true;
    }
    if (sent && controller.force_torque[0]->reading().sample.force_n[2] == 1.25) seen_at = cycle;
    for (std::size_t f = 0; f < kFingers; ++f) {
      if (controller.joints[f]->state() == DeviceState::operational) {
        controller.joints[f]->command_positions(controller.joints[f]->reading().feedback.position_rad);
      }
    }
    controller.master->end_cycle(now, channel);
  }
  EXPECT_GT(seen_at, 10) << "the stuck fault never showed on the bus";
  EXPECT_EQ(controller.force_torque[0]->reading().sample.force_n[0], 0.0);
  ASSERT_EQ(::kill(emulator, SIGTERM), 0);
  EXPECT_EQ(wait_exit_status(emulator), 0);  // a clean stop

  std::ifstream in{events};
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(R"("event":"fault_start","device":"ft0","fault":"stuck")"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find(R"("event":"stopped","detail":"signal")"), std::string::npos) << text.str();
  std::printf("fault command applied after %d cycles; events:\n%s", seen_at - 10, text.str().c_str());
  std::filesystem::remove(config);
  std::filesystem::remove(events);
  std::filesystem::remove(fifo);
}

}  // namespace
}  // namespace handrig::nodes::vcan_test
