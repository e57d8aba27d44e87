#pragma once
// Frames built byte by byte from docs/handrig.dbc, not by the codecs' encoders, for the proxies'
// tests: the expected layout comes from the DBC, independently of the code under test.

#include <cstddef>
#include <cstdint>

#include "handrig/can/frame.hpp"

namespace handrig::nodes::testing {

/// JointFeedback_J0 (0x190, 64 bytes): Statusword 0|16 = 0x0237 (operation enabled) -> 37 02,
/// ModeDisplay 16|8 = 8, SyncCounter 24|8 = `sync_counter`, Position_q0 32|32 = `q0_urad` (1e-6
/// rad per count, little endian); every other signal 0.
inline can::Frame joint_feedback(std::uint8_t sync_counter, std::int32_t q0_urad = 0) {
  can::Frame f{};
  f.id = 0x190;
  f.fd = true;
  f.bitrate_switch = true;
  f.len = 64;
  f.data[0] = 0x37;
  f.data[1] = 0x02;
  f.data[2] = 0x08;
  f.data[3] = sync_counter;
  const auto raw = static_cast<std::uint32_t>(q0_urad);
  for (std::size_t b = 0; b < 4; ++b) f.data[4 + b] = static_cast<std::uint8_t>(raw >> (8 * b));
  return f;
}

/// Tactile_T0 (0x1B0): frame `index` of scan `scan_counter`: FrameIndex 0|8, ScanCounter 8|8,
/// every taxel of the frame = `taxel` (frames 0..3 64 bytes, 62 taxels; frame 4 16 bytes, 8
/// taxels, Status 80|16 = 0 and SyncCounter 96|8 = `sync_counter`).
inline can::Frame tactile_scan_frame(std::uint8_t index, std::uint8_t scan_counter, std::uint8_t taxel,
                                     std::uint8_t sync_counter = 0) {
  can::Frame f{};
  f.id = 0x1B0;
  f.fd = true;
  f.bitrate_switch = true;
  f.len = index < 4 ? 64 : 16;
  f.data[0] = index;
  f.data[1] = scan_counter;
  const std::size_t taxels = index < 4 ? 62 : 8;
  for (std::size_t k = 0; k < taxels; ++k) f.data[2 + k] = taxel;
  if (index == 4) f.data[12] = sync_counter;
  return f;
}

}  // namespace handrig::nodes::testing
