// The device nodes' SDO servers over their object dictionaries: frames built by hand from CiA
// 301's layouts (byte 0 the command specifier: 0x40 initiate upload, 0x2B/0x2F/0x23 expedited
// download of 2/1/4 bytes, 0x60 segment upload request; answers 0x4F/0x4B/0x43 expedited upload
// of 1/2/4 bytes, 0x60 download acknowledged, 0x80 abort), values from the dictionary's own
// definition in docs/protocol.md and CiA 301/402, and the effect of each write on the node's
// behaviour on the bus.

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "handrig/canopen/device_dictionary.hpp"
#include "handrig/canopen/force_torque.hpp"
#include "handrig/canopen/joint_controller.hpp"
#include "handrig/canopen/tactile.hpp"
#include "handrig/nodes/force_torque_node.hpp"
#include "handrig/nodes/joint_controller_node.hpp"
#include "handrig/nodes/tactile_node.hpp"
#include "node_bench.hpp"
#include "scripted_hardware.hpp"

namespace handrig::nodes::testing {
namespace {

using canopen::NmtCommand;
using canopen::NmtState;

can::Frame request(std::uint8_t node, std::initializer_list<std::uint8_t> bytes) {
  can::Frame f{};
  f.id = 0x600U + node;
  f.len = 8;
  std::size_t i = 0;
  for (std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

can::Frame upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub) {
  return request(node, {0x40, static_cast<std::uint8_t>(index & 0xFF), static_cast<std::uint8_t>(index >> 8), sub});
}

/// Expedited download with the size indicated: ccs 1, e = 1, s = 1, n = 4 - size.
can::Frame download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size) {
  const auto command = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
  return request(node, {command, static_cast<std::uint8_t>(index & 0xFF), static_cast<std::uint8_t>(index >> 8), sub,
                        static_cast<std::uint8_t>(value), static_cast<std::uint8_t>(value >> 8),
                        static_cast<std::uint8_t>(value >> 16), static_cast<std::uint8_t>(value >> 24)});
}

/// The one SDO answer among the node's frames (0x580 + node).
can::Frame answer(const std::vector<can::Frame>& frames, std::uint8_t node) {
  const auto found = NodeBench::with_id(frames, 0x580U + node);
  EXPECT_EQ(found.size(), 1U) << "expected one SDO answer from node " << int{node};
  return found.empty() ? can::Frame{} : found[0];
}

std::uint32_t value_of(const can::Frame& f) {
  return std::uint32_t{f.data[4]} | (std::uint32_t{f.data[5]} << 8) | (std::uint32_t{f.data[6]} << 16) |
         (std::uint32_t{f.data[7]} << 24);
}

/// Reads an integer by expedited upload; fails the test on an abort.
std::int64_t read(NodeBench& bench, DeviceNode& node, std::uint16_t index, std::uint8_t sub) {
  const std::uint8_t id = node.node_id().value;
  const can::Frame a = answer(bench.exchange(node, {upload(id, index, sub)}), id);
  EXPECT_EQ(a.data[0] & 0xE3, 0x43) << "not an expedited upload answer, byte 0 = " << int{a.data[0]};
  const int size = 4 - ((a.data[0] >> 2) & 3);
  std::uint32_t raw = value_of(a);
  if (size < 4) raw &= (1U << (8 * size)) - 1U;
  return raw;
}

std::uint32_t abort_code_of(const can::Frame& f) {
  EXPECT_EQ(f.data[0], 0x80) << "not an abort";
  return value_of(f);
}

class JointSdo : public ::testing::Test {
 protected:
  void SetUp() override { bench.exchange(node, {}); }  // boot-up: pre-operational
  NodeBench bench{};
  ScriptedJoints hardware{};
  JointControllerNode node{{.node = {.node = canopen::NodeId{0x10}}}, hardware};
};

TEST_F(JointSdo, DeviceTypeAndIdentity_AsTheProtocolDefinesThem) {
  // 0x1000: CiA 402 (0x0192) servo drive (0x02 in bits 16..23).
  const can::Frame a = answer(bench.exchange(node, {upload(0x10, 0x1000, 0)}), 0x10);
  const std::array<std::uint8_t, 8> expected{0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00};
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), a.data.begin()));
  // "HRIG" = 0x48 0x52 0x49 0x47, product 1, revision 1.0, serial = node id.
  EXPECT_EQ(read(bench, node, 0x1018, 1), 0x48524947);
  EXPECT_EQ(read(bench, node, 0x1018, 2), 1);
  EXPECT_EQ(read(bench, node, 0x1018, 3), 0x00010000);
  EXPECT_EQ(read(bench, node, 0x1018, 4), 0x10);
  EXPECT_EQ(read(bench, node, 0x1018, 0), 4);
}

TEST_F(JointSdo, DeviceName_SegmentedUploadWithToggles) {
  const std::string expected = "handrig joint controller";
  can::Frame a = answer(bench.exchange(node, {upload(0x10, 0x1008, 0)}), 0x10);
  // Segmented, size indicated: 0x41, size in bytes 4..7.
  ASSERT_EQ(a.data[0], 0x41);
  ASSERT_EQ(value_of(a), expected.size());
  std::string text;
  std::uint8_t toggle = 0;
  for (int segment = 0; segment < 10; ++segment) {
    a = answer(bench.exchange(node, {request(0x10, {static_cast<std::uint8_t>(0x60 | toggle)})}), 0x10);
    ASSERT_EQ(a.data[0] & 0xE0, 0x00) << "not an upload segment";
    ASSERT_EQ(a.data[0] & 0x10, toggle) << "toggle of segment " << segment;
    const int unused = (a.data[0] >> 1) & 7;
    text.append(reinterpret_cast<const char*>(&a.data[1]), static_cast<std::size_t>(7 - unused));
    if (a.data[0] & 1) break;  // c: the last segment
    toggle ^= 0x10;
  }
  EXPECT_EQ(text, expected);
}

TEST_F(JointSdo, ProducerHeartbeatTime_WriteChangesThePeriod_ResetCommunicationRestoresIt) {
  // 2 bytes (u16): 0x2B, 50 ms.
  EXPECT_EQ(answer(bench.exchange(node, {download(0x10, 0x1017, 0, 50, 2)}), 0x10).data[0], 0x60);
  EXPECT_EQ(read(bench, node, 0x1017, 0), 50);
  EXPECT_EQ(node.heartbeat_period(), 50ms);
  // The heartbeat already scheduled (100 ms after boot-up) comes, then one every 50 ms.
  std::vector<std::chrono::microseconds> times;
  for (int ms = 1; ms <= 260; ++ms) {
    bench.now += 1ms;
    if (!NodeBench::with_id(bench.exchange(node, {}), 0x710).empty()) times.push_back(bench.now);
  }
  ASSERT_GE(times.size(), 3U);
  EXPECT_EQ(times[2] - times[1], 50ms);
  bench.exchange(node, {NodeBench::nmt(NmtCommand::reset_communication, 0x10)});
  EXPECT_EQ(read(bench, node, 0x1017, 0), 100);
}

TEST_F(JointSdo, Refusals_NameTheCiA301Abort) {
  // 0 ms is below the entry's range (a device of the rig always sends heartbeats).
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {download(0x10, 0x1017, 0, 0, 2)}), 0x10)), 0x06090032U);
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {download(0x10, 0x1018, 1, 7, 4)}), 0x10)), 0x06010002U);
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {upload(0x10, 0x3000, 0)}), 0x10)), 0x06020000U);
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {upload(0x10, 0x1018, 9)}), 0x10)), 0x06090011U);
  // A 1-byte download to the u16 0x1017: too short.
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {download(0x10, 0x1017, 0, 5, 1)}), 0x10)), 0x06070013U);
  // 0x1005 may hold only 0x80.
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {download(0x10, 0x1005, 0, 0x81, 4)}), 0x10)), 0x06090031U);
}

TEST_F(JointSdo, Stopped_NoSdoAnswer) {
  bench.exchange(node, {NodeBench::nmt(NmtCommand::stop_remote_node, 0x10)});
  EXPECT_TRUE(NodeBench::with_id(bench.exchange(node, {upload(0x10, 0x1000, 0)}), 0x590).empty());
}

TEST_F(JointSdo, IdleTransfer_AbortedAfterTheSdoTimeout) {
  ASSERT_EQ(answer(bench.exchange(node, {upload(0x10, 0x1008, 0)}), 0x10).data[0], 0x41);
  bench.now += 999ms;
  EXPECT_TRUE(NodeBench::with_id(bench.exchange(node, {}), 0x590).empty());
  bench.now += 1ms;
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {}), 0x10)), 0x05040000U);
}

TEST_F(JointSdo, AxisObjects_AtTheMultiAxisOffset) {
  hardware.sample.position_rad = {0.1, 0.2, -0.345678, 0.4, 0.5, 0.6};
  hardware.sample.velocity_rad_per_s = {0, 0, 0, 0, 0, -1.5};
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, 0x10)});
  bench.exchange(node, {NodeBench::sync(1)});  // samples the hardware
  // Axis 2 at 0x6064 + 2 * 0x800 = 0x7064, in urad; axis 5's velocity at 0x606C + 0x2800.
  EXPECT_EQ(static_cast<std::int32_t>(read(bench, node, 0x7064, 0)), -345678);
  EXPECT_EQ(static_cast<std::int32_t>(read(bench, node, 0x886C, 0)), -1500000);
  // Supported modes: CSP (bit 7) and CSV (bit 8); switch on disabled after NMT start (0x0240).
  EXPECT_EQ(read(bench, node, 0x6502, 0), 0x180);
  EXPECT_EQ(read(bench, node, 0x6041, 0), 0x0240);
  EXPECT_EQ(read(bench, node, 0x6841, 0), 0x0240);  // one state machine at every axis
  EXPECT_EQ(read(bench, node, 0x6065, 0), 50000);   // 0.05 rad
}

TEST_F(JointSdo, StateMachineAndSetPointBySdo_TakeEffectAsOnTheRpdo) {
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, 0x10), NodeBench::master_heartbeat()});
  // Shutdown, switch on, enable operation (CiA 402 0x06, 0x07, 0x0F), each acting at once.
  for (std::uint32_t word : {0x06U, 0x07U, 0x0FU}) {
    EXPECT_EQ(answer(bench.exchange(node, {download(0x10, 0x6040, 0, word, 2)}), 0x10).data[0], 0x60);
  }
  EXPECT_EQ(node.drive_state(), canopen::DriveState::operation_enabled);
  // Target position of axis 1 (0x687A) = 0.25 rad: applied at the next SYNC, the others held.
  hardware.sample.position_rad = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  bench.exchange(node, {NodeBench::sync(1)});
  EXPECT_EQ(answer(bench.exchange(node, {download(0x10, 0x687A, 0, 250000, 4)}), 0x10).data[0], 0x60);
  const int before = hardware.position_commands;
  bench.exchange(node, {NodeBench::sync(2), NodeBench::master_heartbeat()});
  EXPECT_EQ(hardware.position_commands, before + 1);
  EXPECT_DOUBLE_EQ(hardware.commanded_position[1], 0.25);
  EXPECT_DOUBLE_EQ(hardware.commanded_position[4], 0.5);
  EXPECT_EQ(static_cast<std::int32_t>(read(bench, node, 0x687A, 0)), 250000);
}

TEST_F(JointSdo, FollowingErrorTimeOut_FaultsOnlyAfterTheErrorLastedThatLong) {
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, 0x10), NodeBench::master_heartbeat()});
  EXPECT_EQ(answer(bench.exchange(node, {download(0x10, 0x6066, 0, 5, 2)}), 0x10).data[0], 0x60);
  for (std::uint32_t word : {0x06U, 0x07U, 0x0FU}) bench.exchange(node, {download(0x10, 0x6040, 0, word, 2)});
  EXPECT_EQ(answer(bench.exchange(node, {download(0x10, 0x6060, 0, 8, 1)}), 0x10).data[0], 0x60);
  bench.exchange(node, {NodeBench::sync(1)});  // CSP active
  hardware.sample.following_error_rad = {0, 0, 0.06, 0, 0, 0};  // above the 0.05 rad window
  std::uint8_t counter = 2;
  // 1 ms per SYNC: above the window from t0; the fault comes at t0 + 5 ms, not before.
  for (int cycle = 0; cycle < 5; ++cycle) {
    bench.now += 1ms;
    bench.exchange(node, {download(0x10, 0x607A, 0, 0, 4)});  // keep the RPDO watchdog fed
    bench.exchange(node, {NodeBench::sync(counter++), NodeBench::master_heartbeat()});
    EXPECT_NE(node.drive_state(), canopen::DriveState::fault_reaction_active) << "cycle " << cycle;
  }
  bench.now += 1ms;
  bench.exchange(node, {download(0x10, 0x607A, 0, 0, 4)});
  bench.exchange(node, {NodeBench::sync(counter++)});
  EXPECT_EQ(node.drive_state(), canopen::DriveState::fault_reaction_active);
}

TEST_F(JointSdo, ErrorHistory_NewestFirst_ClearedByWritingZero) {
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, 0x10)});
  bench.exchange(node, {NodeBench::sync(1)});
  bench.exchange(node, {NodeBench::sync(4)});  // two SYNCs missed: EMCY 0xFF03 with 2 in byte 1
  EXPECT_EQ(read(bench, node, 0x1003, 0), 1);
  // Low 16 bits the code, bits 16..23 manufacturer byte 0 (0xFF, whole device), 24..31 byte 1.
  EXPECT_EQ(read(bench, node, 0x1003, 1), 0x02FFFF03);
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {download(0x10, 0x1003, 0, 1, 1)}), 0x10)), 0x06090030U);
  EXPECT_EQ(answer(bench.exchange(node, {download(0x10, 0x1003, 0, 0, 1)}), 0x10).data[0], 0x60);
  EXPECT_EQ(read(bench, node, 0x1003, 0), 0);
}

TEST(ForceTorqueSdo, CalibrationGainAndFilter_ChangeThePublishedWrench) {
  NodeBench bench;
  ScriptedForceTorque hardware;
  ForceTorqueNode node{{.node = {.node = canopen::NodeId{0x21}}}, hardware};
  bench.exchange(node, {});
  // Fz (sub 3) gain 2.0 = 2 000 000 ppm; a filter over 2 samples.
  EXPECT_EQ(answer(bench.exchange(node, {download(0x21, 0x2113, 3, 2'000'000, 4)}), 0x21).data[0], 0x60);
  EXPECT_EQ(answer(bench.exchange(node, {download(0x21, 0x2112, 0, 2, 1)}), 0x21).data[0], 0x60);
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, 0x21)});
  hardware.reading.force_n = {1.0, 0.0, 1.5};
  bench.exchange(node, {NodeBench::sync(1)});
  hardware.reading.force_n = {3.0, 0.0, 2.5};
  const auto out = NodeBench::with_id(bench.exchange(node, {NodeBench::sync(2)}), 0x1A1);
  ASSERT_EQ(out.size(), 1U);
  canopen::ForceTorqueSample sample{};
  ASSERT_EQ(canopen::decode_force_torque_sample(out[0], canopen::NodeId{0x21}, sample), canopen::CodecStatus::ok);
  EXPECT_DOUBLE_EQ(sample.force_n[0], 2.0);  // (1 + 3) / 2
  EXPECT_DOUBLE_EQ(sample.force_n[2], 4.0);  // 2 (1.5 + 2.5) / 2
  // 0x2100 reads what the TPDO sent: Fz 4000 mN.
  EXPECT_EQ(read(bench, node, 0x2100, 3), 4000);
  // Out of the gain's range 0.5..2.0: refused, named as too high.
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {download(0x21, 0x2113, 1, 2'000'001, 4)}), 0x21)),
            0x06090031U);
  // The tare command is write-only.
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {upload(0x21, 0x2110, 0)}), 0x21)), 0x06010001U);
}

TEST(TactileSdo, ScanPeriod_WritableBeforeStartOnly) {
  NodeBench bench;
  ScriptedTactile hardware;
  TactileNode node{{.node = {.node = canopen::NodeId{0x31}}}, hardware};
  bench.exchange(node, {});
  EXPECT_EQ(read(bench, node, 0x2200, 0), 10);
  EXPECT_EQ(answer(bench.exchange(node, {download(0x31, 0x2200, 0, 20, 2)}), 0x31).data[0], 0x60);
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, 0x31)});
  // Scans at SYNCs 1 and 21: the hardware is read twice in 25 SYNCs.
  for (std::uint8_t s = 1; s <= 25; ++s) bench.exchange(node, {NodeBench::sync(s)});
  EXPECT_EQ(hardware.reads, 2);
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {download(0x31, 0x2200, 0, 10, 2)}), 0x31)), 0x08000022U);
  // 4 is below the 5 frames a scan needs.
  bench.exchange(node, {NodeBench::nmt(NmtCommand::enter_pre_operational, 0x31)});
  EXPECT_EQ(abort_code_of(answer(bench.exchange(node, {download(0x31, 0x2200, 0, 4, 2)}), 0x31)), 0x06090032U);
}

TEST(TactileSdo, Threshold_ZeroesTheTaxelsBelowIt) {
  NodeBench bench;
  ScriptedTactile hardware;
  TactileNode node{{.node = {.node = canopen::NodeId{0x31}}}, hardware};
  bench.exchange(node, {});
  EXPECT_EQ(answer(bench.exchange(node, {download(0x31, 0x2201, 0, 10, 1)}), 0x31).data[0], 0x60);
  hardware.image.taxels[0] = 9;
  hardware.image.taxels[1] = 10;
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, 0x31)});
  bench.exchange(node, {NodeBench::sync(1)});
  EXPECT_EQ(node.current_scan().taxels[0], 0);
  EXPECT_EQ(node.current_scan().taxels[1], 10);
  EXPECT_EQ(read(bench, node, 0x2204, 2), 10);  // frame 0's second taxel byte
}

// The PDO mapping records are the layout of the frames the codecs encode: each mapped object,
// read by SDO after the SYNC, is the bytes at its place in the TPDO.
template <typename Node, typename Hardware>
void check_tpdo_matches_mapping(Node& node, Hardware& hardware, NodeBench& bench, std::uint32_t tpdo_id) {
  (void)hardware;
  const std::uint8_t id = node.node_id().value;
  bench.exchange(node, {});
  bench.exchange(node, {NodeBench::nmt(NmtCommand::start_remote_node, id)});
  const auto frames = NodeBench::with_id(bench.exchange(node, {NodeBench::sync(7)}), tpdo_id);
  ASSERT_EQ(frames.size(), 1U);
  const can::Frame& tpdo = frames[0];
  const canopen::PdoLayout& layout = node.dictionary().transmit_pdos()[0];
  // The mapping as the master reads it: 0x1A00 sub 0 and each entry.
  ASSERT_EQ(read(bench, node, 0x1A00, 0), static_cast<std::int64_t>(layout.mapping.size()));
  std::size_t offset = 0;
  for (std::size_t i = 0; i < layout.mapping.size(); ++i) {
    const auto entry = static_cast<std::uint32_t>(read(bench, node, 0x1A00, static_cast<std::uint8_t>(i + 1)));
    const std::size_t bytes = canopen::mapped_bits(entry) / 8U;
    if (!canopen::is_dummy_mapping(entry)) {
      const canopen::SdoMultiplexer object = canopen::mapped_object(entry);
      const auto value = static_cast<std::uint64_t>(read(bench, node, object.index, object.sub_index));
      std::uint64_t in_frame = 0;
      for (std::size_t b = 0; b < bytes; ++b) in_frame |= std::uint64_t{tpdo.data[offset + b]} << (8 * b);
      const std::uint64_t mask = bytes == 8 ? ~0ULL : (1ULL << (8 * bytes)) - 1ULL;
      EXPECT_EQ(value & mask, in_frame) << "object 0x" << std::hex << object.index << ":" << int{object.sub_index}
                                        << " at byte " << std::dec << offset;
    }
    offset += bytes;
  }
  EXPECT_EQ(offset, tpdo.len);
  // The COB-ID the communication record names.
  EXPECT_EQ(read(bench, node, 0x1800, 1), tpdo_id);
}

TEST(PdoMapping, JointFeedback_IsItsMappingRecord) {
  NodeBench bench;
  ScriptedJoints hardware;
  hardware.sample.position_rad = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  hardware.sample.velocity_rad_per_s = {1, -2, 3, -4, 5, -6};
  hardware.sample.following_error_rad = {0.001, -0.002, 0.003, -0.004, 0.005, -0.006};
  JointControllerNode node{{.node = {.node = canopen::NodeId{0x12}}}, hardware};
  check_tpdo_matches_mapping(node, hardware, bench, 0x192);
}

TEST(PdoMapping, ForceTorqueSample_IsItsMappingRecord) {
  NodeBench bench;
  ScriptedForceTorque hardware;
  hardware.reading.force_n = {1.25, -2.5, 7.75};
  hardware.reading.torque_n_m = {0.01, -0.02, 0.03};
  ForceTorqueNode node{{.node = {.node = canopen::NodeId{0x22}}}, hardware};
  check_tpdo_matches_mapping(node, hardware, bench, 0x1A2);
}

TEST(PdoMapping, TactileFrame_IsItsMappingRecord) {
  NodeBench bench;
  ScriptedTactile hardware;
  for (std::size_t t = 0; t < canopen::kTaxelsPerScan; ++t) hardware.image.taxels[t] = static_cast<std::uint8_t>(t * 7);
  TactileNode node{{.node = {.node = canopen::NodeId{0x32}}}, hardware};
  check_tpdo_matches_mapping(node, hardware, bench, 0x1B2);
}

}  // namespace
}  // namespace handrig::nodes::testing
