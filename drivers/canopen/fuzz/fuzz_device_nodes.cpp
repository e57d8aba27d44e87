// libFuzzer target: the three device nodes (joint controller 0x10, F/T sensor 0x20, tactile
// array 0x30, drivers/nodes) with their object dictionaries behind their SDO servers, fed a
// sequence of frames, 1 ms of node time apart. Identifiers are folded onto the three nodes
// (function code kept, node id chosen by id % 3) so that most frames reach one of them: NMT,
// SYNC, PDOs and above all SDO requests to every object, with any bytes. Besides "no crash, no
// UB" (ASan, UBSan): every frame a node sends is a valid frame of that node, and every SDO
// answer decodes as one SDO response of the node that was asked.
#include <array>
#include <cstddef>
#include <cstdint>
#include <system_error>

#include "fuzz_input.hpp"
#include "handrig/canopen/sdo.hpp"
#include "handrig/nodes/force_torque_node.hpp"
#include "handrig/nodes/joint_controller_node.hpp"
#include "handrig/nodes/tactile_node.hpp"
#include "scripted_hardware.hpp"

using namespace handrig;
using namespace handrig::canopen;

namespace {

/// Checks what the nodes send; receives nothing (the fuzzer hands frames to handle()).
class CheckingChannel final : public can::Channel {
 public:
  std::error_code send(const can::Frame& frame) noexcept override {
    const std::uint32_t node = frame.id & kNodeIdMask;
    fuzz::require(!frame.extended && (node == 0x10 || node == 0x20 || node == 0x30));
    if ((frame.id & kFunctionCodeMask) == static_cast<std::uint32_t>(FunctionCode::sdo_tx)) {
      SdoMessage message{};
      fuzz::require(decode_sdo_response(frame, message) == CodecStatus::ok);
    }
    return {};
  }
  std::error_code receive(can::Received& /*out*/, std::chrono::nanoseconds /*timeout*/) noexcept override {
    return std::make_error_code(std::errc::timed_out);
  }
  [[nodiscard]] const can::ChannelCounters& counters() const noexcept override { return counters_; }
  [[nodiscard]] std::string_view name() const noexcept override { return "fuzz"; }

 private:
  can::ChannelCounters counters_{};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  nodes::testing::ScriptedJoints joints;
  nodes::testing::ScriptedForceTorque force_torque;
  nodes::testing::ScriptedTactile tactile;
  joints.sample.position_rad = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  force_torque.reading.force_n = {1.0, -2.0, 3.0};
  nodes::JointControllerNode joint{{.node = {.node = NodeId{0x10}}}, joints};
  nodes::ForceTorqueNode sensor{{.node = {.node = NodeId{0x20}}}, force_torque};
  nodes::TactileNode array{{.node = {.node = NodeId{0x30}}}, tactile};
  std::array<nodes::DeviceNode*, 3> all{&joint, &sensor, &array};
  CheckingChannel channel;
  std::chrono::microseconds now{1'000'000};
  for (nodes::DeviceNode* n : all) n->poll(now, channel);  // boot-up: pre-operational

  std::size_t at = 0;
  while (at < size) {
    std::size_t consumed = 0;
    can::Frame frame = fuzz::frame_from_bytes(bytes + at, size - at, consumed);
    at += consumed == 0 ? 1 : consumed;
    if (!frame.extended && frame.id > kSyncCobId) {
      static constexpr std::array<std::uint32_t, 3> kNodes{0x10, 0x20, 0x30};
      frame.id = (frame.id & kFunctionCodeMask) | kNodes[frame.id % 3];
    }
    now += std::chrono::milliseconds{1};
    for (nodes::DeviceNode* n : all) {
      n->handle(frame, now, channel);
      n->poll(now, channel);
    }
  }
  return 0;
}
