// What a master reads from a device just booted is what the EDS says it reads: every readable
// parameter (an entry that is not PDO-mappable: process data follows the hardware) of each
// device type, uploaded by SDO in pre-operational right after boot-up, equals the dictionary's
// default (the EDS DefaultValue, docs/eds/*.eds, checked against the dictionary by
// canopen_test_eds). The serial number is per device (the node id). CiA 301 fixes some of the
// values independently: 0x1003:0, the number of errors recorded, is 0 on a device with no error
// yet; 0x1001, the error register, is 0.

#include <gtest/gtest.h>

#include "handrig/canopen/device_dictionary.hpp"
#include "handrig/nodes/force_torque_node.hpp"
#include "handrig/nodes/joint_controller_node.hpp"
#include "handrig/nodes/tactile_node.hpp"
#include "node_bench.hpp"
#include "scripted_hardware.hpp"

namespace handrig::nodes::testing {
namespace {

can::Frame upload(std::uint8_t node, canopen::SdoMultiplexer m) {
  can::Frame f{};
  f.id = 0x600U + node;
  f.len = 8;
  f.data[0] = 0x40;
  f.data[1] = static_cast<std::uint8_t>(m.index & 0xFF);
  f.data[2] = static_cast<std::uint8_t>(m.index >> 8);
  f.data[3] = m.sub_index;
  return f;
}

/// The value of an expedited upload answer, sign extended for the integerN types.
std::int64_t value_of(const can::Frame& a, canopen::SdoDataType type) {
  const std::uint32_t size = canopen::fixed_size(type);
  std::uint64_t raw = 0;
  for (std::uint32_t i = 0; i < size; ++i) raw |= std::uint64_t{a.data[4 + i]} << (8 * i);
  if (canopen::is_signed(type) && (raw >> (8 * size - 1)) != 0) raw |= ~0ULL << (8 * size);
  return static_cast<std::int64_t>(raw);
}

void expect_power_on_values(DeviceNode& node) {
  NodeBench bench;
  bench.exchange(node, {});  // boot-up: pre-operational
  const std::uint8_t id = node.node_id().value;
  int checked = 0;
  for (const canopen::DictionaryEntry& e : node.dictionary().entries()) {
    if (e.pdo_mappable || e.entry.access == canopen::SdoAccess::write_only || !canopen::is_integer(e.entry.type)) {
      continue;
    }
    if (e.multiplexer == canopen::SdoMultiplexer{canopen::object::identity, 4}) continue;  // per device
    const auto answers = NodeBench::with_id(bench.exchange(node, {upload(id, e.multiplexer)}), 0x580U + id);
    ASSERT_EQ(answers.size(), 1U);
    const can::Frame& a = answers[0];
    SCOPED_TRACE(::testing::Message() << "node 0x" << std::hex << int{id} << " 0x" << e.multiplexer.index << ":"
                                      << int{e.multiplexer.sub_index} << " (" << e.object_name << ", " << e.name << ")");
    ASSERT_EQ(a.data[0] & 0xE3, 0x43) << "not an expedited upload answer: byte 0 = " << int{a.data[0]};
    const std::int64_t expected = e.default_value + (e.plus_node_id ? id : 0);
    EXPECT_EQ(value_of(a, e.entry.type), expected);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(PowerOn, JointController_ReadsItsDictionaryDefaults) {
  ScriptedJoints hardware;
  JointControllerNode node{{.node = {.node = canopen::NodeId{0x10}}}, hardware};
  expect_power_on_values(node);
}

TEST(PowerOn, ForceTorqueSensor_ReadsItsDictionaryDefaults) {
  ScriptedForceTorque hardware;
  ForceTorqueNode node{{.node = {.node = canopen::NodeId{0x21}}}, hardware};
  expect_power_on_values(node);
}

TEST(PowerOn, TactileArray_ReadsItsDictionaryDefaults) {
  ScriptedTactile hardware;
  TactileNode node{{.node = {.node = canopen::NodeId{0x32}}}, hardware};
  expect_power_on_values(node);
}

// CiA 301: sub-index 0 of the pre-defined error field is the number of errors recorded, so a
// device with no error yet has 0 there, and the EDS's DefaultValue must say 0.
TEST(PowerOn, PreDefinedErrorField_NoErrorsRecorded) {
  for (const auto profile : {canopen::DeviceProfile::joint_controller, canopen::DeviceProfile::force_torque_sensor,
                             canopen::DeviceProfile::tactile_array}) {
    const canopen::DictionaryEntry* e = canopen::device_dictionary(profile).find({0x1003, 0});
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(e->default_value, 0) << canopen::to_string(profile);
    EXPECT_EQ(e->entry.max_value, 8) << "eight errors are kept";
  }
}

}  // namespace
}  // namespace handrig::nodes::testing
