#include "handrig/canopen/ids.hpp"

#include <gtest/gtest.h>

#include "golden.hpp"

namespace handrig::canopen {
namespace {

using testing::golden_frame;

TEST(CanopenIds, DefaultLayout_NodesPerFinger) {
  EXPECT_EQ(joint_controller_node(0).value, 0x10);
  EXPECT_EQ(joint_controller_node(2).value, 0x12);
  EXPECT_EQ(force_torque_node(1).value, 0x21);
  EXPECT_EQ(tactile_node(2).value, 0x32);
  EXPECT_EQ(cob_id(FunctionCode::tpdo1, joint_controller_node(1)), 0x191U);
  EXPECT_EQ(cob_id(FunctionCode::heartbeat, kMasterNode), 0x701U);
}

TEST(CanopenIds, NodeIdValidity_OneTo127) {
  EXPECT_FALSE(is_valid(NodeId{0}));
  EXPECT_TRUE(is_valid(NodeId{1}));
  EXPECT_TRUE(is_valid(NodeId{127}));
  EXPECT_FALSE(is_valid(NodeId{128}));
}

TEST(CanopenIds, Identify_EachDefinedMessage) {
  const NodeId joint{0x10};
  MessageKind kind{};
  ASSERT_EQ(identify_message(golden_frame(0x000, false, {1, 0}), DeviceProfile::joint_controller,
                             joint, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::nmt);
  ASSERT_EQ(identify_message(golden_frame(0x080, false, {}), DeviceProfile::joint_controller,
                             joint, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::sync);
  ASSERT_EQ(identify_message(golden_frame(0x090, false, {}), DeviceProfile::joint_controller,
                             joint, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::emergency);
  ASSERT_EQ(identify_message(golden_frame(0x710, false, {}), DeviceProfile::joint_controller,
                             joint, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::heartbeat);
  ASSERT_EQ(identify_message(golden_frame(0x190, true, {}), DeviceProfile::joint_controller,
                             joint, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::joint_feedback);
  ASSERT_EQ(identify_message(golden_frame(0x210, true, {}), DeviceProfile::joint_controller,
                             joint, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::joint_command);
  ASSERT_EQ(identify_message(golden_frame(0x1A0, true, {}), DeviceProfile::force_torque_sensor,
                             NodeId{0x20}, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::force_torque_sample);
  ASSERT_EQ(identify_message(golden_frame(0x220, false, {}), DeviceProfile::force_torque_sensor,
                             NodeId{0x20}, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::force_torque_command);
  ASSERT_EQ(identify_message(golden_frame(0x1B0, true, {}), DeviceProfile::tactile_array,
                             NodeId{0x30}, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::tactile_scan_frame);
}

TEST(CanopenIds, Identify_Sdo_EveryProfile) {
  // CiA 301 predefined connection set: requests on 0x600 + node, answers on 0x580 + node.
  MessageKind kind{MessageKind::nmt};
  EXPECT_EQ(identify_message(golden_frame(0x610, false, {}), DeviceProfile::joint_controller,
                             NodeId{0x10}, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::sdo_request);
  EXPECT_EQ(identify_message(golden_frame(0x5B2, false, {}), DeviceProfile::tactile_array,
                             NodeId{0x32}, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::sdo_response);
  EXPECT_EQ(identify_message(golden_frame(0x621, false, {}), DeviceProfile::force_torque_sensor,
                             NodeId{0x21}, kind), CodecStatus::ok);
  EXPECT_EQ(kind, MessageKind::sdo_request);
}

TEST(CanopenIds, Identify_UndefinedFunctionOfThisNode_UnknownId) {
  MessageKind kind{MessageKind::nmt};
  // TPDO2 of the joint controller and an RPDO to the tactile array.
  EXPECT_EQ(identify_message(golden_frame(0x290, true, {}), DeviceProfile::joint_controller,
                             NodeId{0x10}, kind), CodecStatus::unknown_id);
  EXPECT_EQ(identify_message(golden_frame(0x230, true, {}), DeviceProfile::tactile_array,
                             NodeId{0x30}, kind), CodecStatus::unknown_id);
  EXPECT_EQ(kind, MessageKind::nmt);  // untouched
}

TEST(CanopenIds, Identify_OtherNodeOrBadFrame_Refused) {
  MessageKind kind{};
  EXPECT_EQ(identify_message(golden_frame(0x191, true, {}), DeviceProfile::joint_controller,
                             NodeId{0x10}, kind), CodecStatus::wrong_id);
  EXPECT_EQ(identify_message(golden_frame(0x190, true, {}), DeviceProfile::joint_controller,
                             NodeId{0}, kind), CodecStatus::bad_node_id);
  auto extended = golden_frame(0x190, true, {});
  extended.extended = true;
  EXPECT_EQ(identify_message(extended, DeviceProfile::joint_controller, NodeId{0x10}, kind),
            CodecStatus::wrong_format);
  auto too_large = golden_frame(0x1090, false, {});
  EXPECT_EQ(identify_message(too_large, DeviceProfile::joint_controller, NodeId{0x10}, kind),
            CodecStatus::wrong_id);
}

TEST(CanopenIds, StatusNames_AreStable) {
  EXPECT_STREQ(to_string(CodecStatus::ok), "ok");
  EXPECT_STREQ(to_string(CodecStatus::wrong_length), "wrong_length");
  EXPECT_STREQ(to_string(CodecStatus::bad_frame_index), "bad_frame_index");
}

}  // namespace
}  // namespace handrig::canopen
