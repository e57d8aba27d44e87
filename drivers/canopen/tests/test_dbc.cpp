// Checks docs/handrig.dbc against the codecs: every message's id and length, its FD attributes,
// and, for a frame of each kind encoded by the codecs, every DBC signal read back from the bytes
// with the DBC's own start bit, length, sign and factor. A signal the DBC has and the test does
// not expect (or the reverse) fails too, so the DBC and the code cannot drift apart silently.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "handrig/canopen/emcy.hpp"
#include "handrig/canopen/force_torque.hpp"
#include "handrig/canopen/joint_controller.hpp"
#include "handrig/canopen/nmt.hpp"
#include "handrig/canopen/sync.hpp"
#include "handrig/canopen/tactile.hpp"

namespace handrig::canopen {
namespace {

struct DbcSignal {
  std::string name;
  std::optional<int> mux_value;  // set for mN signals
  bool is_multiplexor{false};
  unsigned start{0};
  unsigned length{0};
  bool is_signed{false};
  double factor{1.0};
  double offset{0.0};
};

struct DbcMessage {
  std::uint32_t id{0};
  std::string name;
  unsigned length{0};
  bool fd{false};
  bool brs{false};
  std::vector<DbcSignal> signals;
};

std::map<std::uint32_t, DbcMessage> load_dbc() {
  std::ifstream file(HANDRIG_DBC_PATH);
  EXPECT_TRUE(file) << "cannot open " << HANDRIG_DBC_PATH;
  std::map<std::uint32_t, DbcMessage> messages;
  DbcMessage* current = nullptr;
  std::string line;
  while (std::getline(file, line)) {
    std::istringstream in(line);
    std::string word;
    in >> word;
    if (word == "BO_") {
      DbcMessage message{};
      std::string name;
      in >> message.id >> name >> message.length;
      message.name = name.substr(0, name.size() - 1);  // strip ':'
      current = &(messages[message.id] = message);
    } else if (word == "SG_" && current != nullptr) {
      DbcSignal signal{};
      std::string token;
      in >> signal.name >> token;
      if (token == "M") {
        signal.is_multiplexor = true;
        in >> token;
      } else if (token[0] == 'm') {
        signal.mux_value = std::stoi(token.substr(1));
        in >> token;
      }
      std::string layout;
      in >> layout;  // start|length@1+ (factor,offset)
      char sep = 0;
      std::istringstream l(layout);
      l >> signal.start >> sep >> signal.length >> sep >> sep >> sep;
      signal.is_signed = layout.back() == '-';
      std::string scaling;
      in >> scaling;
      std::istringstream s(scaling.substr(1));
      s >> signal.factor >> sep >> signal.offset;
      current->signals.push_back(signal);
    } else if (word == "BA_") {
      std::string attribute, kind;
      std::uint32_t id = 0;
      int value = 0;
      in >> attribute >> kind >> id >> value;
      if (kind == "BO_" && messages.count(id) != 0) {
        if (attribute == "\"VFrameFormat\"") messages[id].fd = value == 14;
        if (attribute == "\"CANFD_BRS\"") messages[id].brs = value == 1;
      }
    } else if (word.empty()) {
      current = nullptr;
    }
  }
  return messages;
}

const std::map<std::uint32_t, DbcMessage>& dbc() {
  static const auto messages = load_dbc();
  return messages;
}

double read_signal(const can::Frame& frame, const DbcSignal& signal) {
  std::uint64_t raw = 0;
  for (unsigned bit = 0; bit < signal.length; ++bit) {
    const unsigned at = signal.start + bit;
    const unsigned byte = frame.data[at / 8];  // promote explicitly: uint8_t >> would be int
    raw |= static_cast<std::uint64_t>((byte >> (at % 8)) & 1U) << bit;
  }
  double value = static_cast<double>(raw);
  if (signal.is_signed && (raw >> (signal.length - 1)) != 0) {
    value -= std::ldexp(1.0, static_cast<int>(signal.length));
  }
  return value * signal.factor + signal.offset;
}

/// Every signal of the frame's message (those of the active multiplexor value) must be in
/// `expected` with its value, and every expected name must be a signal of the message.
void check_frame(const can::Frame& frame, const std::map<std::string, double>& expected) {
  ASSERT_EQ(dbc().count(frame.id), 1U) << "no BO_ for id " << frame.id;
  const DbcMessage& message = dbc().at(frame.id);
  EXPECT_EQ(message.fd, frame.fd) << message.name;
  EXPECT_EQ(message.brs, frame.bitrate_switch) << message.name;
  EXPECT_LE(frame.len, message.length) << message.name;
  std::optional<int> mux;
  for (const DbcSignal& signal : message.signals) {
    if (signal.is_multiplexor) mux = static_cast<int>(read_signal(frame, signal));
  }
  std::size_t checked = 0;
  for (const DbcSignal& signal : message.signals) {
    if (signal.mux_value && signal.mux_value != mux) continue;
    const auto it = expected.find(signal.name);
    if (it == expected.end()) {
      ADD_FAILURE() << message.name << ": DBC signal " << signal.name << " not expected";
      continue;
    }
    EXPECT_LT(signal.start + signal.length, 8U * frame.len + 1) << signal.name;
    EXPECT_NEAR(read_signal(frame, signal), it->second, signal.factor / 2) << message.name << "."
                                                                           << signal.name;
    ++checked;
  }
  EXPECT_EQ(checked, expected.size()) << message.name << ": expected signals missing in the DBC";
}

TEST(CanopenDbc, EveryMessage_HasTheCodecsLength) {
  const std::map<std::string, unsigned> length_by_prefix{
      {"NMT", 2}, {"SYNC", 1}, {"EMCY_", 8}, {"Heartbeat_", 1}, {"JointCommand_", 32},
      {"JointFeedback_", 64}, {"FtSample_", 20}, {"FtCommand_", 1}, {"Tactile_", 64}};
  ASSERT_EQ(dbc().size(), 3U + 3U * 11U);  // NMT, SYNC, master heartbeat; 11 per finger
  for (const auto& [id, message] : dbc()) {
    bool known = false;
    for (const auto& [prefix, length] : length_by_prefix) {
      if (message.name.rfind(prefix, 0) == 0) {
        known = true;
        EXPECT_EQ(message.length, length) << message.name;
      }
    }
    EXPECT_TRUE(known) << message.name;
  }
}

TEST(CanopenDbc, JointFeedback_SignalsMatchCodec) {
  JointFeedback feedback{};
  feedback.statusword = 0x0237;
  feedback.mode_display = OperationMode::cyclic_synchronous_velocity;
  feedback.sync_counter = 239;
  std::map<std::string, double> expected{
      {"Statusword", 0x0237}, {"ModeDisplay", 9}, {"SyncCounter", 239}};
  for (std::size_t i = 0; i < kJointsPerFinger; ++i) {
    const double k = static_cast<double>(i) - 2.5;
    feedback.position_rad[i] = 1.234567 * k;
    feedback.velocity_rad_per_s[i] = -3.5 * k;
    feedback.following_error_rad[i] = 0.01234 * k;
    expected["Position_q" + std::to_string(i)] = feedback.position_rad[i];
    expected["Velocity_q" + std::to_string(i)] = feedback.velocity_rad_per_s[i];
    expected["FollowingError_q" + std::to_string(i)] = feedback.following_error_rad[i];
  }
  for (std::size_t finger = 0; finger < kFingerCount; ++finger) {
    can::Frame frame{};
    ASSERT_EQ(encode_joint_feedback(joint_controller_node(finger), feedback, frame),
              CodecStatus::ok);
    check_frame(frame, expected);
  }
}

TEST(CanopenDbc, JointCommand_BothModesMatchCodec) {
  for (const OperationMode mode : {OperationMode::cyclic_synchronous_position,
                                   OperationMode::cyclic_synchronous_velocity}) {
    JointCommand command{};
    command.controlword = 0x001F;
    command.mode = mode;
    const bool csp = mode == OperationMode::cyclic_synchronous_position;
    std::map<std::string, double> expected{{"Controlword", 0x001F},
                                           {"ModeOfOperation", csp ? 8 : 9}};
    for (std::size_t i = 0; i < kJointsPerFinger; ++i) {
      const double value = 0.75 * (static_cast<double>(i) - 3.0);
      (csp ? command.target_position_rad : command.target_velocity_rad_per_s)[i] = value;
      expected[(csp ? "TargetPosition_q" : "TargetVelocity_q") + std::to_string(i)] = value;
    }
    can::Frame frame{};
    ASSERT_EQ(encode_joint_command(joint_controller_node(2), command, frame), CodecStatus::ok);
    check_frame(frame, expected);
  }
}

TEST(CanopenDbc, ForceTorque_SignalsMatchCodec) {
  ForceTorqueSample sample{};
  sample.force_n = {-1.25, 3.5, 30.0};
  sample.torque_n_m = {0.125, -0.3, 0.00007};
  sample.sample_counter = 65000;
  sample.status.saturated = {false, true, false, false, true, false};
  sample.status.sensor_fault = true;
  sample.sync_counter = 123;
  can::Frame frame{};
  ASSERT_EQ(encode_force_torque_sample(force_torque_node(1), sample, frame), CodecStatus::ok);
  check_frame(frame, {{"Fx", -1.25}, {"Fy", 3.5}, {"Fz", 30.0}, {"Tx", 0.125}, {"Ty", -0.3},
                      {"Tz", 0.00007}, {"SampleCounter", 65000}, {"Saturated_Fx", 0},
                      {"Saturated_Fy", 1}, {"Saturated_Fz", 0}, {"Saturated_Tx", 0},
                      {"Saturated_Ty", 1}, {"Saturated_Tz", 0}, {"TareActive", 0},
                      {"SensorFault", 1}, {"SyncCounter", 123}});
  ASSERT_EQ(encode_force_torque_command(force_torque_node(0), ForceTorqueCommand::clear_tare, frame),
            CodecStatus::ok);
  check_frame(frame, {{"FtCommand", 2}});
}

TEST(CanopenDbc, TactileFrames_MultiplexedSignalsMatchCodec) {
  TactileScan scan{};
  scan.scan_counter = 200;
  for (std::size_t k = 0; k < kTaxelsPerScan; ++k) {
    scan.taxels[k] = static_cast<std::uint8_t>((k * 7) & 0xFF);
  }
  scan.status.taxel_fault = true;
  scan.sync_counter = 77;
  for (std::size_t index = 0; index < kTactileFramesPerScan; ++index) {
    can::Frame frame{};
    ASSERT_EQ(encode_tactile_frame(tactile_node(2), scan, index, frame), CodecStatus::ok);
    std::map<std::string, double> expected{{"FrameIndex", static_cast<double>(index)},
                                           {"ScanCounter", 200}};
    const std::size_t count = index < 4 ? kTaxelsPerFullFrame : kTaxelsInLastFrame;
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t k = kTaxelsPerFullFrame * index + i;
      char name[16];
      std::snprintf(name, sizeof name, "Taxel_%03zu", k);
      expected[name] = kTactilePressureKpaPerCount * scan.taxels[k];
    }
    if (index == 4) {
      expected["TaxelFault"] = 1;
      expected["ScanOverrun"] = 0;
      expected["SyncCounter"] = 77;
    }
    check_frame(frame, expected);
  }
}

TEST(CanopenDbc, ServiceFrames_MatchCodec) {
  can::Frame frame{};
  ASSERT_EQ(encode_nmt({NmtCommand::reset_node, 0x21}, frame), CodecStatus::ok);
  check_frame(frame, {{"NMT_Command", 0x81}, {"NMT_TargetNode", 0x21}});
  ASSERT_EQ(encode_sync({17}, frame), CodecStatus::ok);
  check_frame(frame, {{"SYNC_Counter", 17}});
  ASSERT_EQ(encode_heartbeat({tactile_node(1), NmtState::pre_operational}, frame), CodecStatus::ok);
  check_frame(frame, {{"NMT_State", 0x7F}});
  ASSERT_EQ(encode_heartbeat({kMasterNode, NmtState::operational}, frame), CodecStatus::ok);
  check_frame(frame, {{"NMT_State", 5}});
  ASSERT_EQ(encode_emcy({force_torque_node(2), emcy_code::force_torque_gauge_fault, 0x81,
                         {4, 1, 2, 3, 0}}, frame), CodecStatus::ok);
  check_frame(frame, {{"EMCY_ErrorCode", 0xFF10}, {"EMCY_ErrorRegister", 0x81},
                      {"EMCY_Manufacturer0", 4}, {"EMCY_Manufacturer1", 1},
                      {"EMCY_Manufacturer2", 2}, {"EMCY_Manufacturer3", 3},
                      {"EMCY_Manufacturer4", 0}});
}

}  // namespace
}  // namespace handrig::canopen
