// Encode/decode time per frame of every process-data and service codec. Target: < 50 ns each,
// so that a 1 kHz cycle spends well under a microsecond on the protocol of one finger.
#include <benchmark/benchmark.h>

#include "handrig/canopen/emcy.hpp"
#include "handrig/canopen/force_torque.hpp"
#include "handrig/canopen/joint_controller.hpp"
#include "handrig/canopen/nmt.hpp"
#include "handrig/canopen/sync.hpp"
#include "handrig/canopen/tactile.hpp"

namespace {

using namespace handrig::canopen;
using handrig::can::Frame;

JointFeedback sample_feedback() {
  JointFeedback feedback{};
  feedback.statusword = 0x0237;
  feedback.mode_display = OperationMode::cyclic_synchronous_position;
  feedback.sync_counter = 17;
  for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
    feedback.position_rad[j] = 0.1 * static_cast<double>(j) - 0.2;
    feedback.velocity_rad_per_s[j] = 0.5 - 0.05 * static_cast<double>(j);
    feedback.following_error_rad[j] = 1e-4 * static_cast<double>(j);
  }
  return feedback;
}

JointCommand sample_command() {
  JointCommand command{};
  command.controlword = 0x000F;
  for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
    command.target_position_rad[j] = 0.3 - 0.1 * static_cast<double>(j);
  }
  return command;
}

ForceTorqueSample sample_wrench() {
  ForceTorqueSample sample{};
  sample.force_n = {1.5, -0.25, 12.0};
  sample.torque_n_m = {0.01, -0.02, 0.003};
  sample.sample_counter = 42;
  sample.sync_counter = 17;
  return sample;
}

template <typename Value, typename Encode>
void run_encode(benchmark::State& state, const Value& value, Encode encode) {
  Frame frame{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(encode(value, frame));
    benchmark::ClobberMemory();
  }
}

template <typename Value, typename Decode>
void run_decode(benchmark::State& state, const Frame& frame, Decode decode) {
  Value value{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(decode(frame, value));
    benchmark::ClobberMemory();
  }
}

const NodeId kJoint = joint_controller_node(0);
const NodeId kFt = force_torque_node(0);
const NodeId kTactile = tactile_node(0);

void BM_JointFeedbackEncode(benchmark::State& state) {
  run_encode(state, sample_feedback(), [](const JointFeedback& v, Frame& f) {
    return encode_joint_feedback(kJoint, v, f);
  });
}
void BM_JointFeedbackDecode(benchmark::State& state) {
  Frame frame{};
  (void)encode_joint_feedback(kJoint, sample_feedback(), frame);
  run_decode<JointFeedback>(state, frame, [](const Frame& f, JointFeedback& v) {
    return decode_joint_feedback(f, kJoint, v);
  });
}
void BM_JointCommandEncode(benchmark::State& state) {
  run_encode(state, sample_command(), [](const JointCommand& v, Frame& f) {
    return encode_joint_command(kJoint, v, f);
  });
}
void BM_JointCommandDecode(benchmark::State& state) {
  Frame frame{};
  (void)encode_joint_command(kJoint, sample_command(), frame);
  run_decode<JointCommand>(state, frame, [](const Frame& f, JointCommand& v) {
    return decode_joint_command(f, kJoint, v);
  });
}
void BM_ForceTorqueSampleEncode(benchmark::State& state) {
  run_encode(state, sample_wrench(), [](const ForceTorqueSample& v, Frame& f) {
    return encode_force_torque_sample(kFt, v, f);
  });
}
void BM_ForceTorqueSampleDecode(benchmark::State& state) {
  Frame frame{};
  (void)encode_force_torque_sample(kFt, sample_wrench(), frame);
  run_decode<ForceTorqueSample>(state, frame, [](const Frame& f, ForceTorqueSample& v) {
    return decode_force_torque_sample(f, kFt, v);
  });
}
void BM_TactileFrameEncode(benchmark::State& state) {
  TactileScan scan{};
  for (std::size_t k = 0; k < kTaxelsPerScan; ++k) scan.taxels[k] = static_cast<std::uint8_t>(k);
  Frame frame{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(encode_tactile_frame(kTactile, scan, 1, frame));
    benchmark::ClobberMemory();
  }
}
void BM_TactileFrameDecode(benchmark::State& state) {
  TactileScan scan{};
  Frame frame{};
  (void)encode_tactile_frame(kTactile, scan, 1, frame);
  run_decode<TactileFramePayload>(state, frame, [](const Frame& f, TactileFramePayload& v) {
    return decode_tactile_frame(f, kTactile, v);
  });
}
/// One whole scan: decode and assemble its 5 frames.
void BM_TactileScanAssemble(benchmark::State& state) {
  TactileScan scan{};
  std::array<Frame, kTactileFramesPerScan> frames{};
  for (std::size_t i = 0; i < frames.size(); ++i) (void)encode_tactile_frame(kTactile, scan, i, frames[i]);
  TactileScanAssembler assembler;
  for (auto _ : state) {
    for (const Frame& frame : frames) benchmark::DoNotOptimize(assembler.add(frame, kTactile));
    benchmark::ClobberMemory();
  }
}
void BM_SyncDecode(benchmark::State& state) {
  Frame frame{};
  (void)encode_sync({7}, frame);
  run_decode<SyncMessage>(state, frame, [](const Frame& f, SyncMessage& v) { return decode_sync(f, v); });
}
void BM_HeartbeatDecode(benchmark::State& state) {
  Frame frame{};
  (void)encode_heartbeat({kJoint, NmtState::operational}, frame);
  run_decode<HeartbeatMessage>(state, frame,
                               [](const Frame& f, HeartbeatMessage& v) { return decode_heartbeat(f, v); });
}
void BM_EmcyDecode(benchmark::State& state) {
  Frame frame{};
  (void)encode_emcy({kJoint, emcy_code::following_error, 0x21, {3, 0, 0, 0, 0}}, frame);
  run_decode<EmergencyMessage>(state, frame,
                               [](const Frame& f, EmergencyMessage& v) { return decode_emcy(f, v); });
}

BENCHMARK(BM_JointFeedbackEncode);
BENCHMARK(BM_JointFeedbackDecode);
BENCHMARK(BM_JointCommandEncode);
BENCHMARK(BM_JointCommandDecode);
BENCHMARK(BM_ForceTorqueSampleEncode);
BENCHMARK(BM_ForceTorqueSampleDecode);
BENCHMARK(BM_TactileFrameEncode);
BENCHMARK(BM_TactileFrameDecode);
BENCHMARK(BM_TactileScanAssemble);
BENCHMARK(BM_SyncDecode);
BENCHMARK(BM_HeartbeatDecode);
BENCHMARK(BM_EmcyDecode);

}  // namespace

BENCHMARK_MAIN();
