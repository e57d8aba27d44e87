// rig control's reading of the experiment files: the shipped ones against the paper's values
// (Sec. VIII-C: 100 mm along z_W in 10 s, 7 s for the regrasp; the contacts of the first
// experiment), and errors that name the key.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "handrig/canopen/nmt.hpp"
#include "handrig/emulator/hand_emulator.hpp"
#include "handrig/rig_control/control_config.hpp"
#include "handrig/rig_emulate/emulate_config.hpp"
#include "handrig/rig_resolve/resolve.hpp"

#include <yaml-cpp/yaml.h>

namespace handrig::rig_control {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(ControlConfig, PaperLift_ThePapersMotionGraspAndPhases) {
  const ControlConfig c = load_control_config(HANDRIG_EXPERIMENTS_DIR "/paper-lift.yaml");
  EXPECT_EQ(c.experiment, "paper-lift");
  const grasp_controller::GraspControllerConfig& k = c.controller;
  EXPECT_DOUBLE_EQ(k.motion.amount, 0.100);
  EXPECT_DOUBLE_EQ(k.supervisor.motion_duration_s, 10.0);
  EXPECT_DOUBLE_EQ(k.supervisor.grasp_settle_s, 0.5);
  EXPECT_DOUBLE_EQ(k.supervisor.hold_s, 0.5);
  EXPECT_FALSE(k.motion.regrasp);
  EXPECT_DOUBLE_EQ(k.motion.unit_twist_w(2), 1.0);
  EXPECT_DOUBLE_EQ(k.motion.object_start_w.translation.z(), 0.40);
  EXPECT_DOUBLE_EQ(k.manipulation.object_radius_m, 0.122);
  EXPECT_DOUBLE_EQ(k.object_mass_kg, 0.6);
  EXPECT_DOUBLE_EQ(k.friction_mu, 0.5);
  EXPECT_EQ(k.manipulation.command_mode, manipulation::CommandMode::position);
  EXPECT_EQ(c.hand.period.count(), 1000);
  // The fingers' bases are at 120, 0, -120 degrees: the nearest contacts are 151.8, 34.5, -94.5.
  EXPECT_NEAR(c.initial_contacts_rad[0](1), 151.8 * kDeg, 1e-12);
  EXPECT_NEAR(c.initial_contacts_rad[1](1), 34.5 * kDeg, 1e-12);
  EXPECT_NEAR(c.initial_contacts_rad[2](1), -94.5 * kDeg, 1e-12);
}

TEST(ControlConfig, PaperRegrasp_SevenSecondsRolling) {
  const ControlConfig c = load_control_config(HANDRIG_EXPERIMENTS_DIR "/paper-regrasp.yaml");
  EXPECT_TRUE(c.controller.motion.regrasp);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.motion_duration_s, 7.0);
}

std::string error_of(const std::string& yaml) {
  try {
    (void)parse_control_config(yaml, "x.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ControlConfig, Errors_NameTheKey) {
  EXPECT_NE(error_of("experiment: a\nkind: optimizer\n").find("kind"), std::string::npos);
  EXPECT_NE(error_of("experiment: a\nkind: manipulation\ncontroller: {phases: {hold_s: -1}}\n")
                .find("controller.phases.hold_s"),
            std::string::npos);
  EXPECT_NE(error_of("experiment: a\nkind: manipulation\ncontroller: {command_mode: torque}\n")
                .find("controller.command_mode"),
            std::string::npos);
  EXPECT_NE(error_of("experiment: a\nkind: manipulation\nbus: {layout: bus_per_finger, interfaces: [vcan0]}\n")
                .find("bus.interfaces"),
            std::string::npos);
  EXPECT_NE(error_of("experiment: a\nkind: manipulation\nbogus: 1\n").find("bogus"), std::string::npos);
  EXPECT_EQ(error_of("experiment: a\nkind: manipulation\n"), "");  // every key has a default
  // A repeated key is an error, not "the first one wins" (yaml-cpp keeps both entries).
  EXPECT_NE(error_of("experiment: a\nkind: manipulation\nexperiment: b\n").find("experiment (line 3): duplicate key"),
            std::string::npos)
      << error_of("experiment: a\nkind: manipulation\nexperiment: b\n");
}

// Every controller setting of the file reaches the controller alike on the bus and in process
// (one resolver, rig_resolve); before it, in process ignored tactile_period_cycles.
TEST(ControlConfig, GraspLostAndTactileKeys_ReachTheControllerOnTheBusAndInProcess) {
  const std::string text =
      "experiment: a\nkind: manipulation\ncontroller:\n  tactile_period_cycles: 20\n"
      "  grasp_lost: {after_s: 0.05, min_normal_force_share: 0.4, min_checked_normal_force_n: 2.0}\n";
  const ControlConfig bus = parse_control_config(text, "x.yaml");
  const rig_loop::InProcessConfig local =
      rig_resolve::in_process_config(rig_experiment::parse_manipulation(YAML::Load(text), "x.yaml"));
  for (const grasp_controller::GraspControllerConfig* k : {&bus.controller, &local.controller}) {
    EXPECT_DOUBLE_EQ(k->supervisor.grasp_lost_after_s, 0.05);
    EXPECT_DOUBLE_EQ(k->grasp_loss.min_normal_force_share, 0.4);
    EXPECT_DOUBLE_EQ(k->grasp_loss.min_checked_normal_force_n, 2.0);
  }
  EXPECT_EQ(bus.hand.tactile_period_sync_cycles, 20);
  EXPECT_EQ(local.tactile_period_cycles, 20);
  // And the emulator rig run starts scans at the same period (its file used to leave it out, so
  // the devices scanned every 10 SYNCs whatever the proxies expected).
  const rig_emulate::EmulateConfig emulator = rig_emulate::parse_emulate_config(
      rig_resolve::emulator_yaml(rig_resolve::emulator_description(
          rig_experiment::parse_manipulation(YAML::Load(text), "x.yaml"), {"vcan0", "vcan1", "vcan2"}, true)),
      "emulator.yaml");
  EXPECT_EQ(emulator.emulator.nodes.tactile_period_sync_cycles, 20);
  // Unset, they are the controller's own defaults (docs/controller.md "Grasp lost").
  const ControlConfig plain = parse_control_config("experiment: a\nkind: manipulation\n", "x.yaml");
  const grasp_controller::GraspControllerConfig defaults{};
  EXPECT_DOUBLE_EQ(plain.controller.supervisor.grasp_lost_after_s, defaults.supervisor.grasp_lost_after_s);
  EXPECT_DOUBLE_EQ(plain.controller.grasp_loss.min_normal_force_share, defaults.grasp_loss.min_normal_force_share);
  EXPECT_DOUBLE_EQ(plain.controller.grasp_loss.min_checked_normal_force_n,
                   defaults.grasp_loss.min_checked_normal_force_n);

  const std::string head = "experiment: a\nkind: manipulation\ncontroller: {grasp_lost: ";
  EXPECT_NE(error_of(head + "{after_s: 0}}\n").find("controller.grasp_lost.after_s"), std::string::npos);
  EXPECT_NE(error_of(head + "{min_normal_force_share: 1.0}}\n").find("controller.grasp_lost.min_normal_force_share"),
            std::string::npos);
  EXPECT_NE(error_of(head + "{min_checked_normal_force_n: -1}}\n").find("controller.grasp_lost.min_checked_normal_force_n"),
            std::string::npos);
  EXPECT_NE(error_of(head + "{after: 0.1}}\n").find("after"), std::string::npos);
}

// The model-mismatch keys a campaign sweeps (docs/experiments.md): the F/T sensors' error reaches
// the in-process plant and the emulator alike, and the controller's assumed mass its wrench
// while the plant keeps the true one.
TEST(ControlConfig, FtErrorAndAssumedMass_ReachThePlantTheEmulatorAndTheController) {
  const std::string text =
      "experiment: a\nkind: manipulation\nplant:\n  object: {mass_kg: 0.6}\n"
      "  ft: {force_noise_n: 0.1, torque_noise_n_m: 0.002, force_bias_n: [0.5, -0.25, 1.0],\n"
      "       torque_bias_n_m: [0.01, 0.02, -0.03], seed: 77}\ncontroller:\n  object_mass_kg: 0.84\n";
  const rig_experiment::ManipulationExperiment e = rig_experiment::parse_manipulation(YAML::Load(text), "x.yaml");
  const rig_loop::InProcessConfig local = rig_resolve::in_process_config(e);
  const rig_emulate::EmulateConfig emulator = rig_emulate::parse_emulate_config(
      rig_resolve::emulator_yaml(rig_resolve::emulator_description(e, {"vcan0", "vcan1", "vcan2"}, true)),
      "emulator.yaml");
  const double bias[6] = {0.5, -0.25, 1.0, 0.01, 0.02, -0.03};
  for (const plant_sensors::FtSensorConfig* ft : {&local.plant.ft, &emulator.emulator.plant.ft}) {
    EXPECT_DOUBLE_EQ(ft->force_noise_stddev_n, 0.1);
    EXPECT_DOUBLE_EQ(ft->torque_noise_stddev_n_m, 0.002);
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(ft->bias(i), bias[i]) << "channel " << i;
    EXPECT_EQ(ft->seed, 77U);
  }
  EXPECT_DOUBLE_EQ(local.plant.world.object_mass_kg, 0.6);
  EXPECT_DOUBLE_EQ(emulator.emulator.plant.world.object_mass_kg, 0.6);
  EXPECT_DOUBLE_EQ(local.controller.object_mass_kg, 0.84);
  EXPECT_DOUBLE_EQ(parse_control_config(text, "x.yaml").controller.object_mass_kg, 0.84);
  // Unset: the sensor model's defaults, and a controller that knows the mass.
  const rig_loop::InProcessConfig plain = rig_resolve::in_process_config(
      rig_experiment::parse_manipulation(YAML::Load("experiment: a\nkind: manipulation\n"), "x.yaml"));
  const plant_sensors::FtSensorConfig sensor_defaults{};
  EXPECT_DOUBLE_EQ(plain.plant.ft.force_noise_stddev_n, sensor_defaults.force_noise_stddev_n);
  EXPECT_EQ(plain.plant.ft.seed, sensor_defaults.seed);
  EXPECT_DOUBLE_EQ(plain.controller.object_mass_kg, plain.plant.world.object_mass_kg);
  const std::string head = "experiment: a\nkind: manipulation\nplant: {ft: ";
  EXPECT_NE(error_of(head + "{seed: 1.5}}\n").find("plant.ft.seed"), std::string::npos);
  EXPECT_NE(error_of(head + "{force_noise_n: -1}}\n").find("plant.ft.force_noise_n"), std::string::npos);
  EXPECT_NE(error_of(head + "{force_bias_n: [1, 2]}}\n").find("plant.ft.force_bias_n"), std::string::npos);
  EXPECT_NE(error_of(head + "{bias: 1}}\n").find("bias"), std::string::npos);
  EXPECT_NE(error_of("experiment: a\nkind: manipulation\ncontroller: {object_mass_kg: 0}\n")
                .find("controller.object_mass_kg"),
            std::string::npos);
}

// Soft-finger contacts: the plant's torsional friction reaches the in-process world and the
// emulator's, the controller's model its optimizer and law; point contacts stay the default.
TEST(ControlConfig, SoftContacts_ThePlantsTorsionAndTheControllersModelReachBothSides) {
  const std::string text =
      "experiment: a\nkind: manipulation\nplant: {mu_torsion_m: 0.004}\n"
      "controller: {contact_model: soft, mu_torsion_m: 0.003}\n";
  const rig_experiment::ManipulationExperiment e = rig_experiment::parse_manipulation(YAML::Load(text), "x.yaml");
  const rig_loop::InProcessConfig local = rig_resolve::in_process_config(e);
  const rig_emulate::EmulateConfig emulator = rig_emulate::parse_emulate_config(
      rig_resolve::emulator_yaml(rig_resolve::emulator_description(e, {"vcan0", "vcan1", "vcan2"}, true)),
      "emulator.yaml");
  EXPECT_DOUBLE_EQ(local.plant.world.surface.torsion_friction_m, 0.004);
  EXPECT_DOUBLE_EQ(emulator.emulator.plant.world.surface.torsion_friction_m, 0.004);
  const ControlConfig bus = parse_control_config(text, "x.yaml");
  for (const grasp_controller::GraspControllerConfig* k : {&local.controller, &bus.controller}) {
    EXPECT_DOUBLE_EQ(k->torsion_mu_m, 0.003);
    for (const manipulation::ContactKind kind : k->manipulation.contact_kinds)
      EXPECT_EQ(kind, manipulation::ContactKind::soft_finger);
  }
  const rig_loop::InProcessConfig plain = rig_resolve::in_process_config(
      rig_experiment::parse_manipulation(YAML::Load("experiment: a\nkind: manipulation\n"), "x.yaml"));
  EXPECT_DOUBLE_EQ(plain.plant.world.surface.torsion_friction_m, 0.0);
  for (const manipulation::ContactKind kind : plain.controller.manipulation.contact_kinds)
    EXPECT_EQ(kind, manipulation::ContactKind::point_with_friction);
  const std::string head = "experiment: a\nkind: manipulation\n";
  EXPECT_NE(error_of(head + "controller: {contact_model: soft}\n").find("controller.mu_torsion_m"), std::string::npos);
  EXPECT_NE(error_of(head + "controller: {mu_torsion_m: 0.003}\n").find("only the soft contact model"),
            std::string::npos);
  EXPECT_NE(error_of(head + "controller: {contact_model: hard}\n").find("controller.contact_model"), std::string::npos);
  EXPECT_NE(error_of(head + "plant: {mu_torsion_m: -1}\n").find("plant.mu_torsion_m"), std::string::npos);
}

// The heartbeat consumer and the staleness budget (docs/controller.md "Riding through frame
// loss"): one default, the key reaches the bus hand and config.yaml, a bad value names the key.
TEST(ControlConfig, HeartbeatAndStalenessKeys_DefaultsReachTheBusHandAndBadValuesNameTheKey) {
  const ControlConfig plain = parse_control_config("experiment: a\nkind: manipulation\n", "x.yaml");
  const bus_hand::BusHandConfig defaults{};
  EXPECT_EQ(plain.hand.heartbeat_timeout, defaults.heartbeat_timeout);
  EXPECT_EQ(plain.hand.staleness_budget_cycles, defaults.staleness_budget_cycles);
  // Three producer periods of 100 ms and 50 ms of margin; 20 cycles.
  EXPECT_EQ(plain.hand.heartbeat_timeout, std::chrono::milliseconds{350});
  EXPECT_EQ(plain.hand.staleness_budget_cycles, 20U);
  // The experiment's idea of the devices' heartbeat period is the protocol's and the emulator's.
  EXPECT_EQ(std::chrono::microseconds{std::llround(rig_experiment::kDeviceHeartbeatPeriodS * 1e6)},
            std::chrono::microseconds{canopen::kHeartbeatPeriod});
  EXPECT_EQ(emulator::EmulatorNodeSettings{}.heartbeat_period, std::chrono::microseconds{canopen::kHeartbeatPeriod});

  const std::string text =
      "experiment: a\nkind: manipulation\ncontroller: {heartbeat_timeout_s: 0.5, staleness_budget_cycles: 50}\n";
  const ControlConfig given = parse_control_config(text, "x.yaml");
  EXPECT_EQ(given.hand.heartbeat_timeout, std::chrono::milliseconds{500});
  EXPECT_EQ(given.hand.staleness_budget_cycles, 50U);
  // config.yaml carries both, resolved.
  const YAML::Node resolved =
      YAML::Load(rig_experiment::resolved_yaml(rig_experiment::parse_manipulation(YAML::Load(text), "x.yaml"), "bus"));
  EXPECT_DOUBLE_EQ(resolved["controller"]["heartbeat_timeout_s"].as<double>(), 0.5);
  EXPECT_EQ(resolved["controller"]["staleness_budget_cycles"].as<int>(), 50);
  const YAML::Node resolved_plain = YAML::Load(rig_experiment::resolved_yaml(
      rig_experiment::parse_manipulation(YAML::Load("experiment: a\nkind: manipulation\n"), "x.yaml"), "bus"));
  EXPECT_DOUBLE_EQ(resolved_plain["controller"]["heartbeat_timeout_s"].as<double>(), 0.35);
  EXPECT_EQ(resolved_plain["controller"]["staleness_budget_cycles"].as<int>(), 20);

  const std::string head = "experiment: a\nkind: manipulation\ncontroller: {";
  for (const char* bad : {"heartbeat_timeout_s: 0.1", "heartbeat_timeout_s: 0.05", "heartbeat_timeout_s: -1",
                          "heartbeat_timeout_s: x"}) {
    EXPECT_NE(error_of(head + bad + "}\n").find("controller.heartbeat_timeout_s"), std::string::npos) << bad;
  }
  EXPECT_NE(error_of(head + "heartbeat_timeout_s: 0.1}\n").find("heartbeat period"), std::string::npos);
  EXPECT_EQ(error_of(head + "heartbeat_timeout_s: 0.101}\n"), "");  // just above the period: accepted
  for (const char* bad : {"staleness_budget_cycles: 0", "staleness_budget_cycles: 1001", "staleness_budget_cycles: 2.5",
                          "staleness_budget_cycles: -3", "staleness_budget_cycles: many"}) {
    EXPECT_NE(error_of(head + bad + "}\n").find("controller.staleness_budget_cycles"), std::string::npos) << bad;
  }
  EXPECT_EQ(error_of(head + "staleness_budget_cycles: 1}\n"), "");
  EXPECT_EQ(error_of(head + "staleness_budget_cycles: 1000}\n"), "");
  EXPECT_NE(error_of(head + "staleness_budget: 20}\n").find("staleness_budget"), std::string::npos);  // unknown key
}

}  // namespace
}  // namespace handrig::rig_control
