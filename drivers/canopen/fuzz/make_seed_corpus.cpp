// make_seed_corpus SEEDS.txt OUT_DIR: turns the golden frames of seeds.txt, written in candump's
// text format (ID#HEX classic, ID##<flags><HEX> FD; several frames on a line make one input),
// into fuzzer inputs in the form fuzz_input.hpp reads, one file per line.
//
// Every seed must decode with the codecs it is built with (the hand's node layout tells which
// decoder): a seed left behind by a layout change would only ever exercise the error paths,
// so a stale one fails the build instead of silently weakening the corpus.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "handrig/can/frame.hpp"
#include "handrig/canopen/cia402.hpp"
#include "handrig/canopen/emcy.hpp"
#include "handrig/canopen/force_torque.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/joint_controller.hpp"
#include "handrig/canopen/nmt.hpp"
#include "handrig/canopen/sdo.hpp"
#include "handrig/canopen/sync.hpp"
#include "handrig/canopen/tactile.hpp"

namespace {

namespace canopen = handrig::canopen;

// The decoder a frame of the hand is meant for, by the node layout of ids.hpp (0x10+f joint
// controller, 0x20+f F/T sensor, 0x30+f tactile array).
canopen::CodecStatus decode_seed(const handrig::can::Frame& frame) {
  if (!frame.extended && frame.id == canopen::kNmtCobId) {
    canopen::NmtMessage nmt{};
    return canopen::decode_nmt(frame, nmt);
  }
  if (!frame.extended && frame.id == canopen::kSyncCobId) {
    canopen::SyncMessage sync{};
    return canopen::decode_sync(frame, sync);
  }
  // SDO is every device's, whatever its profile (identify_message does not know it yet).
  const std::uint32_t function = frame.id & canopen::kFunctionCodeMask;
  if (!frame.extended && function == static_cast<std::uint32_t>(canopen::FunctionCode::sdo_rx)) {
    canopen::SdoMessage sdo{};
    return canopen::decode_sdo_request(frame, sdo);
  }
  if (!frame.extended && function == static_cast<std::uint32_t>(canopen::FunctionCode::sdo_tx)) {
    canopen::SdoMessage sdo{};
    return canopen::decode_sdo_response(frame, sdo);
  }
  const canopen::NodeId node{static_cast<std::uint8_t>(frame.id & canopen::kNodeIdMask)};
  canopen::DeviceProfile profile = canopen::DeviceProfile::joint_controller;
  if ((node.value & 0xF0U) == 0x20U) profile = canopen::DeviceProfile::force_torque_sensor;
  if ((node.value & 0xF0U) == 0x30U) profile = canopen::DeviceProfile::tactile_array;
  canopen::MessageKind kind{};
  const canopen::CodecStatus identified = canopen::identify_message(frame, profile, node, kind);
  if (identified != canopen::CodecStatus::ok) return identified;
  switch (kind) {
    case canopen::MessageKind::heartbeat: {
      canopen::HeartbeatMessage heartbeat{};
      return canopen::decode_heartbeat(frame, heartbeat);
    }
    case canopen::MessageKind::emergency: {
      canopen::EmergencyMessage emcy{};
      return canopen::decode_emcy(frame, emcy);
    }
    case canopen::MessageKind::joint_command: {
      canopen::JointCommand command{};
      return canopen::decode_joint_command(frame, node, command);
    }
    case canopen::MessageKind::joint_feedback: {
      canopen::JointFeedback feedback{};
      const canopen::CodecStatus status = canopen::decode_joint_feedback(frame, node, feedback);
      if (status != canopen::CodecStatus::ok) return status;
      canopen::DriveState state{};
      return canopen::decode_statusword(feedback.statusword, state);
    }
    case canopen::MessageKind::force_torque_sample: {
      canopen::ForceTorqueSample sample{};
      return canopen::decode_force_torque_sample(frame, node, sample);
    }
    case canopen::MessageKind::force_torque_command: {
      canopen::ForceTorqueCommand command{};
      return canopen::decode_force_torque_command(frame, node, command);
    }
    case canopen::MessageKind::tactile_scan_frame: {
      canopen::TactileFramePayload payload{};
      return canopen::decode_tactile_frame(frame, node, payload);
    }
    default:
      return canopen::CodecStatus::ok;  // nmt, sync: handled above
  }
}

const char* to_text(canopen::CodecStatus status) {
  switch (status) {
    case canopen::CodecStatus::ok: return "ok";
    case canopen::CodecStatus::wrong_id: return "wrong_id";
    case canopen::CodecStatus::unknown_id: return "unknown_id";
    case canopen::CodecStatus::wrong_format: return "wrong_format";
    case canopen::CodecStatus::wrong_length: return "wrong_length";
    case canopen::CodecStatus::value_out_of_range: return "value_out_of_range";
    case canopen::CodecStatus::bad_frame_index: return "bad_frame_index";
    case canopen::CodecStatus::bad_node_id: return "bad_node_id";
  }
  return "unknown status";
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool append_frame(const std::string& text, std::vector<std::uint8_t>& out,
                  handrig::can::Frame& frame) {
  const auto hash = text.find('#');
  if (hash == std::string::npos) return false;
  const std::uint32_t id = static_cast<std::uint32_t>(std::stoul(text.substr(0, hash), nullptr, 16));
  const bool extended = hash > 3;
  std::size_t at = hash + 1;
  bool fd = false;
  bool brs = false;
  if (at < text.size() && text[at] == '#') {
    fd = true;
    const int flags = hex_value(text[at + 1]);
    if (flags < 0) return false;
    brs = (flags & 1) != 0;
    at += 2;
  }
  std::vector<std::uint8_t> payload;
  for (; at + 1 < text.size() + 1 && at < text.size(); at += 2) {
    const int high = hex_value(text[at]);
    const int low = at + 1 < text.size() ? hex_value(text[at + 1]) : -1;
    if (high < 0 || low < 0) return false;
    payload.push_back(static_cast<std::uint8_t>(high * 16 + low));
  }
  if (payload.size() > frame.data.size()) return false;
  frame = {};
  frame.id = id;
  frame.extended = extended;
  frame.fd = fd;
  frame.bitrate_switch = brs;
  frame.len = static_cast<std::uint8_t>(payload.size());
  for (std::size_t i = 0; i < payload.size(); ++i) frame.data[i] = payload[i];
  out.push_back(static_cast<std::uint8_t>((fd ? 1 : 0) | (extended ? 2 : 0) | (brs ? 8 : 0)));
  out.push_back(static_cast<std::uint8_t>(id & 0xFF));
  out.push_back(static_cast<std::uint8_t>((id >> 8) & 0xFF));
  if (extended) {
    out.push_back(static_cast<std::uint8_t>((id >> 16) & 0xFF));
    out.push_back(static_cast<std::uint8_t>((id >> 24) & 0xFF));
  }
  out.push_back(static_cast<std::uint8_t>(payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_seed_corpus SEEDS.txt OUT_DIR\n";
    return 1;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::cerr << "cannot open " << argv[1] << "\n";
    return 1;
  }
  std::string line;
  int written = 0;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string word;
    std::vector<std::uint8_t> input;
    while (words >> word) {
      handrig::can::Frame frame{};
      if (!append_frame(word, input, frame)) {
        std::cerr << argv[1] << ":" << line_number << ": not a candump frame: " << word << "\n";
        return 1;
      }
      const canopen::CodecStatus status = decode_seed(frame);
      if (status != canopen::CodecStatus::ok) {
        std::cerr << argv[1] << ":" << line_number << ": " << word
                  << " does not decode with the current codecs (" << to_text(status)
                  << "): update the seed to the layout in docs/handrig.dbc\n";
        return 1;
      }
    }
    char name[64];
    std::snprintf(name, sizeof name, "/seed_%03d", written++);
    std::ofstream(std::string(argv[2]) + name, std::ios::binary)
        .write(reinterpret_cast<const char*>(input.data()), static_cast<std::streamsize>(input.size()));
  }
  std::cout << "wrote " << written << " seeds to " << argv[2] << "\n";
  return 0;
}
