// libFuzzer target: decode_joint_feedback (+ statusword decoding).
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "handrig/canopen/cia402.hpp"
#include "handrig/canopen/joint_controller.hpp"
using namespace handrig::canopen;
using handrig::can::Frame;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const Frame frame = fuzz::frame_from_bytes(bytes, size);
  JointFeedback feedback{};
  if (decode_joint_feedback(frame, joint_controller_node(0), feedback) == CodecStatus::ok) {
    Frame again{};
    fuzz::require(encode_joint_feedback(joint_controller_node(0), feedback, again) ==
                  CodecStatus::ok);
    JointFeedback twice{};
    fuzz::require(decode_joint_feedback(again, joint_controller_node(0), twice) == CodecStatus::ok);
    fuzz::require(twice.position_rad == feedback.position_rad);
    fuzz::require(twice.velocity_rad_per_s == feedback.velocity_rad_per_s);
    fuzz::require(twice.following_error_rad == feedback.following_error_rad);
    fuzz::require(twice.sync_counter == feedback.sync_counter &&
                  twice.sync_counter <= kMaxSyncCounterOverflow);
    DriveState state{};
    (void)decode_statusword(feedback.statusword, state);
  }
  return 0;
}
