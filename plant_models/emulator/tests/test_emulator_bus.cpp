// The emulated hand on the in-process bus, with BusMaster and the proxies of drivers/nodes as the
// controller, in lockstep. Expected values come from the protocol (docs/protocol.md: bring-up at
// the 4th SYNC, the scalings), the servo's closed-form step response, the plant's static
// equilibrium, and a re-derivation here of the documented tactile scaling.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "emulated_hand.hpp"

namespace handrig::emulator::testing {
namespace {

TEST(EmulatorBus, PowerOn_NineBootUpsThenOperationalAtTheFourthSync) {
  EmulatedHand hand;
  hand.power_on();
  EXPECT_TRUE(hand.master->all_in(nodes::DeviceState::pre_operational));
  // NMT start with SYNC 1, then shutdown, switch on, enable operation one per cycle: the 4th
  // SYNC's feedback reports operation enabled (docs/protocol.md "Bring-up").
  EXPECT_EQ(hand.bring_up(), 4);
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(hand.emulator->joint_node(f).drive_state(), canopen::DriveState::operation_enabled);
    EXPECT_EQ(hand.joints[f]->counters().boot_ups, 1U);
    EXPECT_EQ(hand.ft[f]->nmt_state(), canopen::NmtState::operational);
    EXPECT_EQ(hand.tactile[f]->nmt_state(), canopen::NmtState::operational);
    EXPECT_TRUE(hand.emulator->joint_binding(f).energised());
  }
  EXPECT_EQ(hand.emulator->cycles(), 4U);  // one plant step per SYNC
  EXPECT_EQ(hand.sink.reports, 0);
  EXPECT_EQ(hand.master->counters().frames_unclaimed, 0U);
}

TEST(EmulatorBus, PositionHold_KeepsTheGraspedObjectWithinATenthOfAMillimetre) {
  EmulatedHand hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  const kinematics::Vec3 start = hand.emulator->state().object.position_m;
  double worst = 0.0;
  for (int c = 0; c < 1000; ++c) {
    hand.cycle_holding();
    worst = std::max(worst, (hand.emulator->state().object.position_m - start).norm());
  }
  // The plant's own check of this grasp (plant_models/hand_plant): a static equilibrium, G x = -f_g.
  EXPECT_LT(worst, 1e-4);
  std::printf("worst object displacement over 1000 SYNCs on the bus: %.3e m\n", worst);
  const double weight = 0.6 * 9.81;
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(hand.joints[f]->state(), nodes::DeviceState::operational);
    EXPECT_EQ(hand.ft[f]->state(), nodes::DeviceState::operational);
    EXPECT_EQ(hand.joints[f]->counters().emergencies, 0U);
    EXPECT_EQ(hand.joints[f]->counters().cycles_without_data, 0U);
    EXPECT_NEAR(hand.emulator->state().fingers[f].contact.force_on_object_w_n.z(), weight / 3.0, 1e-3);
    // The joints stay where they were commanded: the bus reading within the servo's yield.
    for (std::size_t j = 0; j < 6; ++j) {
      EXPECT_NEAR(hand.joints[f]->reading().feedback.position_rad[j], hand.grasp(f)[j], 1e-3);
    }
  }
  EXPECT_EQ(hand.sink.reports, 0);
}

TEST(EmulatorBus, CspStep_JointFollowsTheServoModelsSecondOrderResponse) {
  EmulatorConfig config{};
  config.plant.integrator.input_hold = joint_servo::InputHold::zero_order;  // a step stays a step
  config.initial.object_position_m = kinematics::Vec3{0.0, 0.0, -10.0};       // far away: no contact
  config.initial.use_joint_positions = true;
  for (auto& q : config.initial.joint_positions_rad) q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  EmulatedHand hand{config};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  for (int c = 0; c < 5; ++c) hand.cycle_holding();
  constexpr double kStep = 0.002;  // [rad], inside the velocity and torque limits' linear range
  nodes::JointArray target = hand.grasp(1);
  target[1] += kStep;
  auto command = [&] {
    for (std::size_t f = 0; f < kFingers; ++f) hand.joints[f]->command_positions(f == 1 ? target : hand.grasp(f));
  };
  // RPDO sent in this cycle, applied at the next SYNC; the step after that one integrates it.
  hand.cycle(command);
  hand.cycle(command);  // SYNC: applied; feedback still at rest
  EXPECT_NEAR(hand.joints[1]->reading().feedback.position_rad[1], 0.2, 1e-6);
  const joint_servo::JointServoParams p{};
  const double wn = std::sqrt(p.kp_n_m_per_rad / p.inertia_kg_m2);
  const double zeta = (p.viscous_damping_n_m_s_per_rad + p.kd_n_m_s_per_rad) /
                      (2.0 * std::sqrt(p.kp_n_m_per_rad * p.inertia_kg_m2));
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  for (int n = 1; n <= 40; ++n) {
    hand.cycle(command);
    const double t = n * 1e-3;
    const double expected =
        kStep * (1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)));
    // 1 urad/count on the bus (0.5 urad rounding) + the integrator's 1e-7 rad.
    EXPECT_NEAR(hand.joints[1]->reading().feedback.position_rad[1] - 0.2, expected, 0.6e-6) << "t = " << t;
    // The following error is demand - actual at 10 urad/count.
    EXPECT_NEAR(hand.joints[1]->reading().feedback.following_error_rad[1], kStep - expected, 5e-6 + 0.6e-6);
  }
  // The other joints did not move.
  EXPECT_NEAR(hand.joints[1]->reading().feedback.position_rad[0], 0.1, 1e-6);
  EXPECT_NEAR(hand.joints[0]->reading().feedback.position_rad[1], 0.2, 1e-6);
}

TEST(EmulatorBus, ForceTorqueOnTheBus_EqualsThePlantsReadingWithinTheQuantization) {
  EmulatedHand hand;
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  hand_plant::HandState sampled{};
  int compared = 0;
  for (int c = 0; c < 200; ++c) {
    hand.cycle([&] {
      hand.hold_grasp();
      for (std::size_t f = 0; f < kFingers; ++f) {
        const nodes::ForceTorqueReading& r = hand.ft[f]->reading();
        ASSERT_TRUE(r.stamp.fresh);
        const plant_sensors::FtSample& s = sampled.fingers[f].ft;
        for (std::size_t a = 0; a < 3; ++a) {
          // 1 mN per count: rounding is within half of it.
          EXPECT_LE(std::fabs(r.sample.force_n[a] - s.wrench(static_cast<int>(a))), 0.5e-3 + 1e-12);
          EXPECT_LE(std::fabs(r.sample.torque_n_m[a] - s.wrench(static_cast<int>(a) + 3)), 0.5e-5 + 1e-12);
        }
        EXPECT_EQ(r.sample.status.saturated, (std::array<bool, 6>{}));
        ++compared;
      }
    }, [&] { sampled = hand.emulator->state(); });
  }
  EXPECT_EQ(compared, 600);
  // And it is the grasp's wrench: in W each fingertip is pushed down by a third of the weight.
  const hand_plant::FingerState& f0 = hand.emulator->state().fingers[0];
  EXPECT_NEAR(f0.true_wrench_sensor.head<3>().norm(), f0.contact.force_on_object_w_n.norm(), 1e-9);
  EXPECT_GT(std::fabs(hand.ft[0]->reading().sample.force_n[2]), 5.0);
}

/// docs/emulator.md: the emulated array's converter is the bus's by default (8 bits of 0.4 kPa),
/// so plant code c is sent as c counts; a 12-bit array with 400 kPa full scale is re-encoded,
/// c * 4e5 / 4095 Pa as round(p / 400 Pa) counts, at most 255.
std::uint8_t as_sent(std::uint16_t code) { return static_cast<std::uint8_t>(code); }
std::uint8_t re_encoded_12_bit(std::uint16_t code) {
  const double counts = std::round(code * 4.0e5 / 4095.0 / 400.0);
  return static_cast<std::uint8_t>(counts > 255.0 ? 255.0 : counts);
}

/// Every scan on the bus against the plant's image at the SYNC it was read at.
void check_scans(const EmulatorConfig& config, std::uint8_t (*expected_bus_count)(std::uint16_t)) {
  EmulatedHand hand{config};
  hand.power_on();
  std::map<std::uint64_t, hand_plant::HandState> at_cycle;
  std::array<std::uint64_t, kFingers> completed{};
  int scans_checked = 0;
  hand.master->bring_up_all();
  for (auto& p : hand.joints) p->enable();
  for (int c = 1; c <= 60; ++c) {
    hand.cycle(
        [&] {
          for (std::size_t f = 0; f < kFingers; ++f) {
            if (hand.joints[f]->state() == nodes::DeviceState::operational) hand.joints[f]->command_positions(hand.grasp(f));
            if (hand.tactile[f]->scans_completed() == completed[f]) continue;
            completed[f] = hand.tactile[f]->scans_completed();
            // The scan is read at SYNC 1, 11, 21, ... and complete 4 cycles later.
            const std::uint64_t read_at = hand.emulator->cycles() - 4;
            ASSERT_EQ(read_at % 10, 1U);
            const hand_description::TactileImage& image = at_cycle.at(read_at).fingers[f].tactile;
            const canopen::TactileScan& scan = hand.tactile[f]->reading().scan;
            int nonzero = 0;
            for (std::size_t k = 0; k < canopen::kTaxelsPerScan; ++k) {
              ASSERT_EQ(scan.taxels[k], expected_bus_count(image[k])) << "finger " << f << " taxel " << k;
              nonzero += scan.taxels[k] != 0 ? 1 : 0;
            }
            EXPECT_GT(nonzero, 4);  // the contact's footprint
            ++scans_checked;
          }
        },
        [&] { at_cycle[hand.emulator->cycles()] = hand.emulator->state(); });
  }
  EXPECT_EQ(scans_checked, 3 * 6);  // scans read at 1, 11, ..., 51, complete by cycle 55
  EXPECT_EQ(hand.sink.reports, 0);
}

TEST(EmulatorBus, TactileScanOnTheBus_EqualsThePlantsImage) {
  const EmulatorConfig config{};
  ASSERT_EQ(config.plant.tactile.bits, 8);
  ASSERT_DOUBLE_EQ(config.plant.tactile.full_scale_pressure_pa, 255 * 400.0);
  check_scans(config, as_sent);
}

TEST(EmulatorBus, TactileScanOfA12BitPlant_ReEncodedToBusCounts) {
  EmulatorConfig config{};
  config.plant.tactile.bits = 12;
  config.plant.tactile.full_scale_pressure_pa = 4.0e5;
  check_scans(config, re_encoded_12_bit);
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in{path, std::ios::binary};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string run_recorded(const std::filesystem::path& log, std::uint64_t fault_seed) {
  EmulatorConfig config{};
  config.fault_seed = fault_seed;
  // Faults that draw random numbers, to show the seeded generators replay too.
  config.faults.push_back({.device = {.kind = DeviceKind::force_torque, .finger = 1}, .kind = FaultKind::drop,
                           .start_cycle = 50, .duration_cycles = 100, .fraction = 0.3});
  config.faults.push_back({.device = {.kind = DeviceKind::tactile, .finger = 2}, .kind = FaultKind::corrupt,
                           .start_cycle = 80, .duration_cycles = 50, .fraction = 0.5,
                           .corrupt_mode = CorruptMode::payload});
  {
    EmulatedHand hand{config, log};
    hand.power_on();
    if (hand.bring_up() != 4) return {};
    for (int c = 0; c < 300; ++c) hand.cycle_holding();
    (void)hand.recorder->flush();
  }
  return slurp(log);
}

TEST(EmulatorBus, Lockstep_TwoRunsWithTheSameInputsGiveByteIdenticalBusLogs) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string a = run_recorded(dir / "handrig_emulator_run_a.log", 7);
  const std::string b = run_recorded(dir / "handrig_emulator_run_b.log", 7);
  ASSERT_FALSE(a.empty());
  // 304 cycles of SYNC, 3 x (joint + F/T) TPDOs, RPDOs, tactile frames: thousands of lines.
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), 304 * 9);
  EXPECT_TRUE(a == b) << "the two runs' candump logs differ";
  // A different fault seed draws different frames to drop: the logs differ (the check is not vacuous).
  const std::string c = run_recorded(dir / "handrig_emulator_run_c.log", 8);
  EXPECT_FALSE(a == c);
  std::filesystem::remove(dir / "handrig_emulator_run_a.log");
  std::filesystem::remove(dir / "handrig_emulator_run_b.log");
  std::filesystem::remove(dir / "handrig_emulator_run_c.log");
}

TEST(EmulatorBus, BusPerFinger_OnePlantStepPerSyncCycle) {
  EmulatorConfig config{};
  config.layout = ChannelLayout::bus_per_finger;
  EmulatedHand hand{config};
  hand.power_on();
  ASSERT_EQ(hand.bring_up(), 4);
  for (int c = 0; c < 100; ++c) hand.cycle_holding();
  // Every emulator channel saw the master's SYNC (one VirtualBus here), the plant stepped once.
  EXPECT_EQ(hand.emulator->cycles(), 104U);
  EXPECT_NEAR(hand.emulator->state().time_s, 0.104, 1e-12);
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(hand.joints[f]->state(), nodes::DeviceState::operational);
    EXPECT_EQ(hand.ft[f]->counters().cycles_without_data, 0U);
  }
}

}  // namespace
}  // namespace handrig::emulator::testing

namespace handrig::emulator::testing {
namespace {

/// One bus per finger, as the protocol's default layout: three VirtualBuses, each with its own
/// BusMaster (and the finger's 3 proxies) and one emulator channel.
TEST(EmulatorBus, ThreeBuses_EachFingerOnItsOwnBusWithItsOwnMaster) {
  EmulatorConfig config{};
  config.layout = ChannelLayout::bus_per_finger;
  std::array<std::unique_ptr<can::VirtualBus>, kFingers> buses{};
  std::array<std::unique_ptr<can::VirtualChannel>, kFingers> master_channels{}, emulator_channels{};
  std::array<can::Channel*, kFingers> channels{};
  for (std::size_t f = 0; f < kFingers; ++f) {
    buses[f] = std::make_unique<can::VirtualBus>();
    master_channels[f] = std::make_unique<can::VirtualChannel>(*buses[f], "master");
    emulator_channels[f] = std::make_unique<can::VirtualChannel>(*buses[f], "emu");
    channels[f] = emulator_channels[f].get();
  }
  HandEmulator emulator{config, channels};
  CountingSink sink;
  std::array<std::unique_ptr<nodes::JointControllerProxy>, kFingers> joints{};
  std::array<std::unique_ptr<nodes::ForceTorqueProxy>, kFingers> ft{};
  std::array<std::unique_ptr<nodes::TactileProxy>, kFingers> tactile{};
  std::array<std::unique_ptr<nodes::BusMaster>, kFingers> masters{};
  for (std::size_t f = 0; f < kFingers; ++f) {
    joints[f] = std::make_unique<nodes::JointControllerProxy>(
        nodes::ProxyConfig{.node = canopen::joint_controller_node(f), .diagnostics = &sink});
    ft[f] = std::make_unique<nodes::ForceTorqueProxy>(nodes::ProxyConfig{.node = canopen::force_torque_node(f), .diagnostics = &sink});
    tactile[f] = std::make_unique<nodes::TactileProxy>(nodes::ProxyConfig{.node = canopen::tactile_node(f), .diagnostics = &sink});
    const std::array<nodes::DeviceProxy*, 3> mine{joints[f].get(), ft[f].get(), tactile[f].get()};
    masters[f] = std::make_unique<nodes::BusMaster>(nodes::BusMasterConfig{}, mine);
  }
  std::chrono::microseconds now{1s};
  auto deliver = [&] {
    for (auto& b : buses) b->deliver();
  };
  emulator.step(now);  // boot-up on every bus
  deliver();
  for (std::size_t f = 0; f < kFingers; ++f) {
    masters[f]->receive(now, *master_channels[f]);
    masters[f]->bring_up_all();
    joints[f]->enable();
  }
  auto grasp = [&](std::size_t f) {
    nodes::JointArray q{};
    for (std::size_t j = 0; j < 6; ++j) q[j] = emulator.initial_joints()[f](static_cast<int>(j));
    return q;
  };
  int operational_at = 0;
  const kinematics::Vec3 start = emulator.state().object.position_m;
  for (int cycle = 1; cycle <= 300; ++cycle) {
    for (std::size_t f = 0; f < kFingers; ++f) masters[f]->begin_cycle(now, *master_channels[f]);
    deliver();
    emulator.step(now);  // three SYNCs k: one plant step
    const hand_plant::HandState sampled = emulator.state();
    deliver();
    bool all = true;
    for (std::size_t f = 0; f < kFingers; ++f) {
      masters[f]->receive(now, *master_channels[f]);
      all = all && masters[f]->all_in(nodes::DeviceState::operational);
      if (joints[f]->state() == nodes::DeviceState::operational) joints[f]->command_positions(grasp(f));
      if (operational_at != 0) {
        ASSERT_TRUE(ft[f]->reading().stamp.fresh);
        EXPECT_LE(std::fabs(ft[f]->reading().sample.force_n[2] - sampled.fingers[f].ft.wrench(2)), 0.5e-3 + 1e-12);
      }
      masters[f]->end_cycle(now, *master_channels[f]);
    }
    if (all && operational_at == 0) operational_at = cycle;
    deliver();
    emulator.step(now);
    now += 1ms;
    for (auto& b : buses) b->advance_time(1ms);
  }
  EXPECT_EQ(operational_at, 4);
  EXPECT_EQ(emulator.cycles(), 300U);
  EXPECT_LT((emulator.state().object.position_m - start).norm(), 1e-4);
  for (std::size_t f = 0; f < kFingers; ++f) {
    EXPECT_EQ(joints[f]->counters().cycles_without_data, 0U);
    EXPECT_EQ(masters[f]->counters().frames_unclaimed, 0U);  // each bus carries its finger only
    EXPECT_EQ(tactile[f]->scans_completed(), 30U);
  }
  EXPECT_EQ(sink.reports, 0);
}

}  // namespace
}  // namespace handrig::emulator::testing
