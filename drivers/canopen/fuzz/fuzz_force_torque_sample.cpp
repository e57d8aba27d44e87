// libFuzzer target: decode_force_torque_sample.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "handrig/canopen/force_torque.hpp"
using namespace handrig::canopen;
using handrig::can::Frame;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const Frame frame = fuzz::frame_from_bytes(bytes, size);
  ForceTorqueSample sample{};
  if (decode_force_torque_sample(frame, force_torque_node(0), sample) == CodecStatus::ok) {
    Frame again{};
    fuzz::require(encode_force_torque_sample(force_torque_node(0), sample, again) ==
                  CodecStatus::ok);
    ForceTorqueSample twice{};
    fuzz::require(decode_force_torque_sample(again, force_torque_node(0), twice) ==
                  CodecStatus::ok);
    fuzz::require(twice.force_n == sample.force_n && twice.torque_n_m == sample.torque_n_m);
    fuzz::require(twice.sample_counter == sample.sample_counter && twice.status == sample.status);
    fuzz::require(twice.sync_counter == sample.sync_counter &&
                  twice.sync_counter <= kMaxSyncCounterOverflow);
  }
  return 0;
}
