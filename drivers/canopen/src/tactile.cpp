#include "handrig/canopen/tactile.hpp"

#include "handrig/canopen/detail/bytes.hpp"

namespace handrig::canopen {
namespace {

constexpr std::size_t kHeaderLength = 2;
constexpr std::size_t kLastFrameStatusOffset = kHeaderLength + kTaxelsInLastFrame;  // 10
constexpr std::size_t kLastFrameSyncCounterOffset = kLastFrameStatusOffset + 2;       // 12
constexpr std::uint16_t kTaxelFaultBit = 0x0001;
constexpr std::uint16_t kScanOverrunBit = 0x0002;
constexpr std::size_t kLastFrameIndex = kTactileFramesPerScan - 1;

constexpr std::size_t taxels_in_frame(std::size_t index) noexcept {
  return index == kLastFrameIndex ? kTaxelsInLastFrame : kTaxelsPerFullFrame;
}
constexpr std::uint8_t length_of_frame(std::size_t index) noexcept {
  return index == kLastFrameIndex ? kTactileLastFrameLength : kTactileFullFrameLength;
}

}  // namespace

CodecStatus encode_tactile_frame(NodeId node, const TactileScan& scan, std::size_t frame_index,
                                 can::Frame& frame) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  if (frame_index >= kTactileFramesPerScan) return CodecStatus::bad_frame_index;
  if (frame_index == kLastFrameIndex && scan.sync_counter > kMaxSyncCounterOverflow) {
    return CodecStatus::value_out_of_range;
  }
  can::Frame out =
      detail::make_frame(cob_id(FunctionCode::tpdo1, node), true, length_of_frame(frame_index));
  detail::put_u8(out.data, 0, static_cast<std::uint8_t>(frame_index));
  detail::put_u8(out.data, 1, scan.scan_counter);
  const std::size_t first_taxel = kTaxelsPerFullFrame * frame_index;
  for (std::size_t i = 0; i < taxels_in_frame(frame_index); ++i) {
    out.data[kHeaderLength + i] = scan.taxels[first_taxel + i];
  }
  if (frame_index == kLastFrameIndex) {
    std::uint16_t status = 0;
    if (scan.status.taxel_fault) status |= kTaxelFaultBit;
    if (scan.status.scan_overrun) status |= kScanOverrunBit;
    detail::put_u16(out.data, kLastFrameStatusOffset, status);
    detail::put_u8(out.data, kLastFrameSyncCounterOffset, scan.sync_counter);
  }
  frame = out;
  return CodecStatus::ok;
}

CodecStatus decode_tactile_frame(const can::Frame& frame, NodeId node,
                                 TactileFramePayload& payload) noexcept {
  if (!is_valid(node)) return CodecStatus::bad_node_id;
  if (frame.id != cob_id(FunctionCode::tpdo1, node)) return CodecStatus::wrong_id;
  if (!detail::has_format(frame, true)) return CodecStatus::wrong_format;
  if (frame.len < kHeaderLength) return CodecStatus::wrong_length;
  const std::size_t index = frame.data[0];
  if (index >= kTactileFramesPerScan) return CodecStatus::bad_frame_index;
  if (frame.len != length_of_frame(index)) return CodecStatus::wrong_length;
  if (index == kLastFrameIndex &&
      frame.data[kLastFrameSyncCounterOffset] > kMaxSyncCounterOverflow) {
    return CodecStatus::value_out_of_range;
  }
  TactileFramePayload decoded{};
  decoded.frame_index = static_cast<std::uint8_t>(index);
  decoded.scan_counter = frame.data[1];
  decoded.taxel_count = static_cast<std::uint8_t>(taxels_in_frame(index));
  for (std::size_t i = 0; i < decoded.taxel_count; ++i) {
    decoded.taxels[i] = frame.data[kHeaderLength + i];
  }
  if (index == kLastFrameIndex) {
    const std::uint16_t status = detail::get_u16(frame.data, kLastFrameStatusOffset);
    decoded.status.taxel_fault = (status & kTaxelFaultBit) != 0;
    decoded.status.scan_overrun = (status & kScanOverrunBit) != 0;
    decoded.sync_counter = frame.data[kLastFrameSyncCounterOffset];
  }
  payload = decoded;
  return CodecStatus::ok;
}

void TactileScanAssembler::start(std::uint8_t scan_counter) noexcept {
  partial_ = TactileScan{};
  partial_.scan_counter = scan_counter;
  received_frames_ = 0;
}

TactileAssemblyReport TactileScanAssembler::add(const TactileFramePayload& payload) noexcept {
  // A hand-made payload may be inconsistent; check it as the decoder would have.
  if (payload.frame_index >= kTactileFramesPerScan) {
    return {TactileAssemblyStatus::bad_frame, payload.scan_counter, 0,
            CodecStatus::bad_frame_index};
  }
  if (payload.taxel_count != taxels_in_frame(payload.frame_index)) {
    return {TactileAssemblyStatus::bad_frame, payload.scan_counter, 0, CodecStatus::wrong_length};
  }
  if (payload.frame_index == kLastFrameIndex && payload.sync_counter > kMaxSyncCounterOverflow) {
    return {TactileAssemblyStatus::bad_frame, payload.scan_counter, 0,
            CodecStatus::value_out_of_range};
  }
  TactileAssemblyReport report{TactileAssemblyStatus::frame_accepted, payload.scan_counter, 0,
                               CodecStatus::ok};
  if (received_frames_ == 0) {
    start(payload.scan_counter);
  } else if (payload.scan_counter != partial_.scan_counter) {
    report = {TactileAssemblyStatus::mixed_scan, partial_.scan_counter,
              static_cast<std::uint8_t>(kAllTactileFrames & ~received_frames_), CodecStatus::ok};
    start(payload.scan_counter);
  }
  const auto bit = static_cast<std::uint8_t>(1U << payload.frame_index);
  if ((received_frames_ & bit) != 0) {
    return {TactileAssemblyStatus::duplicate_frame, payload.scan_counter, 0, CodecStatus::ok};
  }
  const std::size_t first_taxel = kTaxelsPerFullFrame * payload.frame_index;
  for (std::size_t i = 0; i < payload.taxel_count; ++i) {
    partial_.taxels[first_taxel + i] = payload.taxels[i];
  }
  if (payload.frame_index == kLastFrameIndex) {
    partial_.status = payload.status;
    partial_.sync_counter = payload.sync_counter;
  }
  received_frames_ = static_cast<std::uint8_t>(received_frames_ | bit);
  if (received_frames_ == kAllTactileFrames) {
    completed_ = partial_;
    received_frames_ = 0;
    // A mixed-scan report outranks completion only if both happened at once, which needs a
    // one-frame scan: impossible with 5 frames, so completion is reported here.
    return {TactileAssemblyStatus::scan_complete, completed_.scan_counter, 0, CodecStatus::ok};
  }
  return report;
}

TactileAssemblyReport TactileScanAssembler::add(const can::Frame& frame, NodeId node) noexcept {
  TactileFramePayload payload{};
  const CodecStatus status = decode_tactile_frame(frame, node, payload);
  if (status != CodecStatus::ok) {
    return {TactileAssemblyStatus::bad_frame, 0, 0, status};
  }
  return add(payload);
}

TactileAssemblyReport TactileScanAssembler::expire() noexcept {
  if (received_frames_ == 0) return {};
  const TactileAssemblyReport report{
      TactileAssemblyStatus::incomplete_scan, partial_.scan_counter,
      static_cast<std::uint8_t>(kAllTactileFrames & ~received_frames_), CodecStatus::ok};
  received_frames_ = 0;
  return report;
}

}  // namespace handrig::canopen
