// The YAML configuration of rig emulate: the shipped example parses into the documented values,
// and each kind of mistake is reported with the path of the key at fault.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "handrig/rig_emulate/emulate_config.hpp"

namespace handrig::rig_emulate {
namespace {

using emulator::DeviceKind;
using emulator::FaultKind;

TEST(EmulateConfig, ShippedExample_ParsesIntoItsValues) {
  const EmulateConfig c = load_emulate_config(HANDRIG_EMULATE_EXAMPLE);
  EXPECT_EQ(c.emulator.time_mode, emulator::TimeMode::lockstep);
  EXPECT_DOUBLE_EQ(c.emulator.plant.sync_period_s, 0.001);
  EXPECT_EQ(c.emulator.layout, emulator::ChannelLayout::one_bus);
  ASSERT_EQ(c.interfaces.size(), 1U);
  EXPECT_EQ(c.interfaces[0], "vcan0");
  EXPECT_DOUBLE_EQ(c.emulator.plant.world.object_radius_m, 0.122);
  EXPECT_DOUBLE_EQ(c.emulator.initial.object_position_m.z(), 0.56);
  EXPECT_DOUBLE_EQ(c.emulator.initial.sites[0].longitude_rad, 2.0943951023931953);
  EXPECT_EQ(c.emulator.nodes.heartbeat_period, std::chrono::milliseconds{100});
  ASSERT_EQ(c.emulator.faults.size(), 2U);
  const emulator::FaultSpec& bias = c.emulator.faults[0];
  EXPECT_EQ(bias.device, (emulator::DeviceRef{.kind = DeviceKind::force_torque, .finger = 1}));
  EXPECT_EQ(bias.kind, FaultKind::bias);
  EXPECT_EQ(bias.start_cycle, 2000U);     // 2.0 s at 1 ms
  EXPECT_EQ(bias.duration_cycles, 1000U);
  EXPECT_DOUBLE_EQ(bias.values[2], 0.5);
  EXPECT_EQ(c.emulator.faults[1].late_cycles, 2U);
  EXPECT_EQ(c.emulator.faults[1].start_cycle, 4000U);
}

TEST(EmulateConfig, EmptyDocument_IsTheDefaults) {
  const EmulateConfig c = parse_emulate_config("");
  EXPECT_EQ(c.emulator.time_mode, emulator::TimeMode::lockstep);
  EXPECT_TRUE(c.emulator.faults.empty());
}

TEST(EmulateConfig, Identities_ADeviceThatSaysItIsAnother) {
  const EmulateConfig c =
      parse_emulate_config("nodes: {identities: [{device: ft1, product_code: 0x3, serial_number: 0x1234}]}");
  ASSERT_EQ(c.emulator.nodes.identities.size(), 1U);
  EXPECT_EQ(c.emulator.nodes.identities[0].first, (emulator::DeviceRef{DeviceKind::force_torque, 1}));
  // The vendor and revision not given are the protocol's: "HRIG", 1.0.
  EXPECT_EQ(c.emulator.nodes.identities[0].second,
            (canopen::DeviceIdentity{.vendor_id = 0x48524947, .product_code = 3, .revision_number = 0x00010000,
                                     .serial_number = 0x1234}));
}

// docs/emulator.md: --iface overrides bus.interfaces. The file's own list is then not checked
// (the issue: a file's one interface refused three --iface for bus_per_finger); the override is.
TEST(EmulateConfig, InterfaceOverride_ReplacesTheFilesListAndIsCheckedAgainstTheLayout) {
  const std::string file{"bus: {layout: bus_per_finger, interfaces: [vcan0]}"};
  const EmulateConfig three = parse_emulate_config(file, "test.yaml", {"can0", "can1", "can2"});
  EXPECT_EQ(three.interfaces, (std::vector<std::string>{"can0", "can1", "can2"}));
  EXPECT_EQ(three.emulator.layout, emulator::ChannelLayout::bus_per_finger);
  const EmulateConfig one = parse_emulate_config("bus: {interfaces: [vcan0]}", "test.yaml", {"can7"});
  EXPECT_EQ(one.interfaces, (std::vector<std::string>{"can7"}));
  try {
    (void)parse_emulate_config(file, "test.yaml", {"can0"});
    ADD_FAILURE() << "one --iface for bus_per_finger was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "test.yaml: --iface: given 1 time(s); layout bus_per_finger needs 3 interface(s)");
  }
}

std::string error_of(const std::string& yaml) {
  try {
    (void)parse_emulate_config(yaml, "test.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(EmulateConfig, Errors_NameTheKeyThatIsWrong) {
  EXPECT_EQ(error_of("tiem: {}"),
            "test.yaml: tiem: unknown key (expected one of: time, bus, object, grasp, plant, nodes, faults)");
  EXPECT_EQ(error_of("time: {mode: fast}"), "test.yaml: time.mode: expected lockstep or realtime, got 'fast'");
  EXPECT_EQ(error_of("object: {radius_m: -1}"), "test.yaml: object.radius_m: must be a positive number");
  EXPECT_EQ(error_of("object: {position_m: [0, 0]}"), "test.yaml: object.position_m: expected a list of 3 numbers");
  EXPECT_EQ(error_of("object: {mass_kg: heavy}"), "test.yaml: object.mass_kg: bad value 'heavy'");
  EXPECT_EQ(error_of("bus: {layout: bus_per_finger, interfaces: [vcan0]}"),
            "test.yaml: bus.interfaces: layout bus_per_finger needs 3 interface(s)");
  EXPECT_EQ(error_of("faults: {schedule: [{device: ft1, kind: bias}, {device: ft1, kind: melt}]}"),
            "test.yaml: faults.schedule[1].kind: unknown fault kind 'melt' (silent, late, drop, duplicate, corrupt, "
            "babble, emcy, stuck, saturate, bias, stop_following)");
  EXPECT_EQ(error_of("faults: {schedule: [{device: ft9, kind: bias}]}"),
            "test.yaml: faults.schedule[0].device: unknown device 'ft9' (joint0..2, ft0..2, tactile0..2)");
  EXPECT_EQ(error_of("faults: {schedule: [{device: ft1, kind: drop, fraction: 2}]}"),
            "test.yaml: faults.schedule[0]: fraction: must be within 0..1");
  EXPECT_EQ(error_of("faults: {schedule: [{device: ft1, kind: drop, colour: red}]}").rfind(
                "test.yaml: faults.schedule[0].colour: unknown key", 0),
            0U);
  EXPECT_EQ(error_of("object: {radius_m: 0.05, radius_m: 0.06}"),
            "test.yaml: object.radius_m: duplicate key (each key may appear once)");
  EXPECT_EQ(error_of("nodes: {tactile_period_cycles: 3}"),
            "test.yaml: nodes.tactile_period_cycles: must be 5 (a scan's frames) .. 1000 (object 0x2200)");
  EXPECT_EQ(error_of("nodes: {heartbeat_period_s: 0.1005}"),
            "test.yaml: nodes.heartbeat_period_s: must be a whole number of milliseconds up to 65.535 s (CANopen "
            "objects 0x1016/0x1017)");
  EXPECT_EQ(error_of("nodes: {identities: [{device: ft1}]}"), "test.yaml: nodes.identities[0].product_code: missing");
  EXPECT_EQ(error_of("nodes: {identities: [{device: ft1, product_code: 3}, {device: ft1, product_code: 4}]}"),
            "test.yaml: nodes.identities[1].device: 'ft1' given twice");
  EXPECT_EQ(error_of("nodes: {identities: [{device: hand, product_code: 3}]}"),
            "test.yaml: nodes.identities[0].device: unknown device 'hand' (joint0..2, ft0..2, tactile0..2)");
  EXPECT_EQ(error_of("grasp: {joint_positions_rad: [[0, 0, 0, 0, 0, 0], [0, 0], [0, 0, 0, 0, 0, 0]]}"),
            "test.yaml: grasp.joint_positions_rad[1]: expected 6 angles");
  EXPECT_EQ(error_of("time: [1, 2]"), "test.yaml: time: expected a mapping");
}

}  // namespace
}  // namespace handrig::rig_emulate
