#pragma once
// The two sides of the hand for tests on a real bus: all 9 device nodes behind one socket
// (DeviceSide) and all 9 proxies with the BusMaster behind another (ControllerSide), each
// driven in lockstep by waiting for the frames it needs (never by sleeping). Time is bus time on
// both sides: the SYNCs sent (controller) or handled (devices) x kCyclePeriod, as in the rig's
// lockstep mode. On the steady clock a process that User-Mode Linux leaves unscheduled for longer
// than the 150 ms heartbeat timeout made a device look lost (and its commands unsent) in a run
// that should be deterministic.

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <memory>
#include <vector>

#include "handrig/nodes/bus_master.hpp"
#include "handrig/nodes/force_torque_node.hpp"
#include "handrig/nodes/force_torque_proxy.hpp"
#include "handrig/nodes/joint_controller_node.hpp"
#include "handrig/nodes/joint_controller_proxy.hpp"
#include "handrig/nodes/tactile_node.hpp"
#include "handrig/nodes/tactile_proxy.hpp"
#include "scripted_hardware.hpp"
#include "vcan_test_support.hpp"

namespace handrig::nodes::vcan_test {

using namespace std::chrono_literals;
using can::vcan_test::kGuard;
inline constexpr std::size_t kFingers = canopen::kFingerCount;

inline std::chrono::microseconds steady_now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch());
}

/// One lockstep cycle of bus time.
inline constexpr std::chrono::microseconds kCyclePeriod{1000};

/// Joints that reach their set-point by the next SYNC, and a F/T sensor whose Fx grows by 1 mN
/// a sample (sample n, counted from 0, reads (n + 1) mN): both sides can check values by hand.
class FollowingJoints final : public JointHardware {
 public:
  HardwareFault read(JointSample& sample) noexcept override {
    sample.position_rad = position_;
    return {};
  }
  void command_position(const JointArray& position_rad) noexcept override { position_ = position_rad; }
  void command_velocity(const JointArray& /*velocity*/) noexcept override {}
  void set_power_stage(bool /*on*/) noexcept override {}
  void quick_stop() noexcept override {}

 private:
  JointArray position_{};
};

class RampForceTorque final : public ForceTorqueHardware {
 public:
  HardwareFault read(WrenchReading& reading) noexcept override {
    ++reads_;
    reading.force_n[0] = 0.001 * reads_;
    return {};
  }

 private:
  int reads_{0};
};

/// Taxel k of scan s reads (k + s) mod 256.
class CountingTactile final : public TactileHardware {
 public:
  HardwareFault read(TactileImage& image) noexcept override {
    for (std::size_t k = 0; k < image.taxels.size(); ++k) image.taxels[k] = static_cast<std::uint8_t>(k + scans_);
    ++scans_;
    return {};
  }

 private:
  std::size_t scans_{0};
};

class DeviceSide {
 public:
  DeviceSide() {
    for (std::size_t f = 0; f < kFingers; ++f) {
      joints[f] = std::make_unique<JointControllerNode>(
          JointControllerNodeConfig{.node = {.node = canopen::joint_controller_node(f)}}, joint_hardware[f]);
      force_torque[f] = std::make_unique<ForceTorqueNode>(
          ForceTorqueNodeConfig{.node = {.node = canopen::force_torque_node(f)}}, ft_hardware[f]);
      tactile[f] = std::make_unique<TactileNode>(TactileNodeConfig{.node = {.node = canopen::tactile_node(f)}},
                                                 tactile_hardware[f]);
    }
    // Tactile first and joint controllers last: the joint feedback of finger 2 is then the last
    // frame of a cycle, so a controller that has it has everything the cycle carries.
    for (auto& n : tactile) order.push_back(n.get());
    for (auto& n : force_torque) order.push_back(n.get());
    for (auto& n : joints) order.push_back(n.get());
  }

  void poll(can::Channel& channel) {
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (running[i]) order[i]->poll(bus_time, channel);
    }
  }
  /// A SYNC advances the devices' bus time by one cycle before it is handled.
  void handle(const can::Frame& frame, can::Channel& channel) {
    if (frame.id == canopen::kSyncCobId && !frame.extended) bus_time += kCyclePeriod;
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (running[i]) order[i]->handle(frame, bus_time, channel);
    }
    poll(channel);
  }
  /// Handles frames until a SYNC has been handled (false on the guard).
  bool run_until_sync(can::Channel& channel) {
    can::Received r{};
    for (;;) {
      if (channel.receive(r, kGuard)) return false;
      if (r.kind != can::Received::Kind::frame) continue;
      handle(r.frame, channel);
      if (r.frame.id == canopen::kSyncCobId) return true;
    }
  }

  std::array<FollowingJoints, kFingers> joint_hardware{};
  std::array<RampForceTorque, kFingers> ft_hardware{};
  std::array<CountingTactile, kFingers> tactile_hardware{};
  std::array<std::unique_ptr<JointControllerNode>, kFingers> joints{};
  std::array<std::unique_ptr<ForceTorqueNode>, kFingers> force_torque{};
  std::array<std::unique_ptr<TactileNode>, kFingers> tactile{};
  std::vector<DeviceNode*> order{};
  std::array<bool, 3 * kFingers> running{true, true, true, true, true, true, true, true, true};
  std::chrono::microseconds bus_time{0};  ///< SYNCs handled x kCyclePeriod
};

class CountingSink final : public DiagnosticSink {
 public:
  void on_dropped_frame(const DroppedFrame& /*dropped*/) noexcept override { ++reports; }
  int reports{0};
};

class ControllerSide {
 public:
  ControllerSide() {
    std::vector<DeviceProxy*> all;
    for (std::size_t f = 0; f < kFingers; ++f) {
      joints[f] = std::make_unique<JointControllerProxy>(ProxyConfig{.node = canopen::joint_controller_node(f), .diagnostics = &sink});
      force_torque[f] = std::make_unique<ForceTorqueProxy>(ProxyConfig{.node = canopen::force_torque_node(f), .diagnostics = &sink});
      tactile[f] = std::make_unique<TactileProxy>(ProxyConfig{.node = canopen::tactile_node(f), .diagnostics = &sink});
    }
    for (auto& p : joints) all.push_back(p.get());
    for (auto& p : force_torque) all.push_back(p.get());
    for (auto& p : tactile) all.push_back(p.get());
    proxies = all;
    master = std::make_unique<BusMaster>(BusMasterConfig{}, all);
  }

  void enable_all() {
    for (auto& p : joints) p->enable();
    for (auto& p : force_torque) p->enable();
    for (auto& p : tactile) p->enable();
  }

  /// Receives and dispatches until `done()` holds (false on the guard).
  template <typename Done>
  bool receive_until(can::Channel& channel, Done&& done) {
    can::Received r{};
    while (!done()) {
      if (channel.receive(r, kGuard)) return false;
      if (r.kind == can::Received::Kind::frame) master->dispatch(r.frame, bus_time);
    }
    master->poll(bus_time);
    return true;
  }

  /// Sends the next SYNC, one cycle of bus time on.
  void begin_cycle(can::Channel& channel) {
    bus_time += kCyclePeriod;
    master->begin_cycle(bus_time, channel);
  }
  void end_cycle(can::Channel& channel) { master->end_cycle(bus_time, channel); }

  /// This cycle's joint and F/T readings are all in (those not in `ignore`, index 0..5 =
  /// joints 0..2, F/T 0..2).
  [[nodiscard]] bool cycle_data_complete(const std::array<bool, 6>& ignore = {}) const {
    for (std::size_t f = 0; f < kFingers; ++f) {
      if (!ignore[f] && !joints[f]->reading().stamp.fresh) return false;
      if (!ignore[3 + f] && !force_torque[f]->reading().stamp.fresh) return false;
    }
    return true;
  }

  CountingSink sink{};
  std::array<std::unique_ptr<JointControllerProxy>, kFingers> joints{};
  std::array<std::unique_ptr<ForceTorqueProxy>, kFingers> force_torque{};
  std::array<std::unique_ptr<TactileProxy>, kFingers> tactile{};
  std::vector<DeviceProxy*> proxies{};
  std::unique_ptr<BusMaster> master{};
  std::chrono::microseconds bus_time{0};  ///< SYNCs sent x kCyclePeriod
};

/// The control law of these tests: joint j of finger f goes to 0.001 * (cycle + j) + 0.1 * f rad.
inline JointArray targets_for(int cycle, std::size_t finger) {
  JointArray q{};
  for (std::size_t j = 0; j < q.size(); ++j) q[j] = 0.001 * (cycle + static_cast<int>(j)) + 0.1 * static_cast<double>(finger);
  return q;
}

}  // namespace handrig::nodes::vcan_test
