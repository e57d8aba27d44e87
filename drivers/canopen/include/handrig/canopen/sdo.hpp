#pragma once
// Service data objects (CiA 301): the frames a client (the master, a tool) and a device's SDO
// server exchange to read ("upload") and write ("download") its object dictionary. Requests go
// client -> server on COB-ID 0x600 + node, responses server -> client on 0x580 + node; both are
// classic frames of exactly 8 bytes: byte 0 the command specifier and its flags, bytes 1..2 the
// object index (little endian), byte 3 the sub-index, bytes 4..7 data, size or abort code (a
// segment uses bytes 1..7 for data). Pure codecs of bytes; the server's state machine is
// sdo_server.hpp.

#include <array>
#include <cstdint>

#include "handrig/can/frame.hpp"
#include "handrig/canopen/codec_status.hpp"
#include "handrig/canopen/ids.hpp"

namespace handrig::canopen {

/// SDO abort codes (CiA 301, "SDO abort codes"). Values checked against two independent tables:
/// python-canopen's canopen/sdo/exceptions.py (SdoAbortedError.CODES) and the CANopenNode-style
/// CO_SDO_abortCode_t enum in rozum-robotics/Rozum-Servo-Drives-API src/co_common.h; the
/// length and range sub-codes (0x06070012/13, 0x06090031/32), which python-canopen's table
/// lacks, also against the Ethernet POWERLINK stack's EplSdoAc.h (Linux staging drivers/epl),
/// which reuses the CiA 301 values. All three agree on every value below.
namespace sdo_abort {
inline constexpr std::uint32_t toggle_bit_not_alternated = 0x05030000;
inline constexpr std::uint32_t protocol_timed_out = 0x05040000;
/// Client/server command specifier not valid or unknown (also: block transfer, not served here).
inline constexpr std::uint32_t command_specifier_not_valid = 0x05040001;
inline constexpr std::uint32_t unsupported_access = 0x06010000;
inline constexpr std::uint32_t read_of_write_only = 0x06010001;
inline constexpr std::uint32_t write_of_read_only = 0x06010002;
inline constexpr std::uint32_t object_does_not_exist = 0x06020000;
/// Data type does not match, length of service parameter does not match.
inline constexpr std::uint32_t length_mismatch = 0x06070010;
inline constexpr std::uint32_t length_too_high = 0x06070012;
inline constexpr std::uint32_t length_too_low = 0x06070013;
inline constexpr std::uint32_t sub_index_does_not_exist = 0x06090011;
/// Invalid value for parameter (value range of parameter exceeded).
inline constexpr std::uint32_t value_range_exceeded = 0x06090030;
inline constexpr std::uint32_t value_too_high = 0x06090031;
inline constexpr std::uint32_t value_too_low = 0x06090032;
inline constexpr std::uint32_t general_error = 0x08000000;
}  // namespace sdo_abort

/// The meaning of an SDO abort code, for people: CiA 301's text for the code (its table "SDO
/// abort codes", first letter lower case, no full stop), e.g. "sub-index does not exist" for
/// 0x06090011. Knows the 15 codes of sdo_abort and the other CiA 301 codes a real device may
/// send (block transfer, PDO mapping, hardware, application state); "unknown abort code"
/// otherwise. Never null; a static string.
[[nodiscard]] const char* describe_sdo_abort(std::uint32_t code) noexcept;

/// An object dictionary entry's address: 16-bit index and 8-bit sub-index.
struct SdoMultiplexer {
  std::uint16_t index{0};
  std::uint8_t sub_index{0};
  friend constexpr bool operator==(SdoMultiplexer, SdoMultiplexer) = default;
};

/// What one SDO frame is. The same names serve requests and responses: a response answers the
/// request of the same name (the command specifier's number differs per direction, e.g. an
/// initiate download is ccs 1 in the request and scs 3 in its response; the codec maps them).
enum class SdoCommand : std::uint8_t {
  initiate_download,  ///< request ccs 1, response scs 3
  download_segment,   ///< request ccs 0, response scs 1
  initiate_upload,    ///< request ccs 2, response scs 2
  upload_segment,     ///< request ccs 3, response scs 0
  abort_transfer,     ///< cs 4 both ways
  /// Block transfers (request ccs 6 / 5): recognised so that a server can refuse them with
  /// sdo_abort::command_specifier_not_valid, not implemented. Requests only; as responses
  /// (scs 5 / 6) they are value_out_of_range.
  block_download,
  block_upload,
};

/// Largest data in one SDO frame: 4 bytes expedited, 7 in a segment.
inline constexpr std::uint8_t kSdoExpeditedMax = 4;
inline constexpr std::uint8_t kSdoSegmentMax = 7;
/// Every SDO frame is 8 bytes (CiA 301).
inline constexpr std::uint8_t kSdoFrameLength = 8;

/// One SDO frame, either direction. Which fields count depends on `command`:
/// * initiate_download request / initiate_upload response: `expedited`, `size_indicated`; if
///   expedited, `data[0 .. data_length)` with data_length 1..4 when the size is indicated and
///   4 (the frame's 4 bytes, size unspecified) when not; if segmented and size_indicated,
///   `size` = the whole value's length in bytes.
/// * initiate_download response, initiate_upload request: the multiplexer only.
/// * download_segment request / upload_segment response: `toggle`, `last_segment`,
///   `data[0 .. data_length)` with data_length 0..7.
/// * download_segment response / upload_segment request: `toggle` only.
/// * abort_transfer: multiplexer and `abort_code`.
/// * block_download / block_upload requests: the multiplexer bytes (block initiate layout) and
///   the raw command byte in `block_command_byte`.
/// Unused fields are zero after decoding and ignored by encoding.
struct SdoMessage {
  /// The server's node id (from 0x600 + node or 0x580 + node).
  NodeId node{};
  SdoCommand command{SdoCommand::abort_transfer};
  SdoMultiplexer multiplexer{};
  bool expedited{false};
  bool size_indicated{false};
  /// Segmented initiate with size indicated: the value's length in bytes.
  std::uint32_t size{0};
  bool toggle{false};
  /// Segment's c bit: no more segments follow.
  bool last_segment{false};
  /// Bytes of `data` that carry the value.
  std::uint8_t data_length{0};
  std::array<std::uint8_t, kSdoSegmentMax> data{};
  std::uint32_t abort_code{0};
  std::uint8_t block_command_byte{0};
  friend constexpr bool operator==(const SdoMessage&, const SdoMessage&) = default;
};

/// A request (client -> server, COB-ID 0x600 + message.node). value_out_of_range for a
/// combination the layout cannot carry (expedited with data_length 0 or > 4, or not 4 without
/// the size; a segment with more than 7 bytes; a block command: not encoded here).
[[nodiscard]] CodecStatus encode_sdo_request(const SdoMessage& message, can::Frame& frame) noexcept;
/// Decodes any node's request (0x601..0x67F). wrong_id for other identifiers, wrong_format for
/// extended, remote or FD frames, wrong_length unless 8 bytes, value_out_of_range for command
/// specifier 7 (unknown). Reserved bits and bytes are ignored, as CiA 301 asks.
[[nodiscard]] CodecStatus decode_sdo_request(const can::Frame& frame, SdoMessage& message) noexcept;

/// A response (server -> client, COB-ID 0x580 + message.node). value_out_of_range as for
/// requests, and for block commands.
[[nodiscard]] CodecStatus encode_sdo_response(const SdoMessage& message,
                                              can::Frame& frame) noexcept;
/// Decodes any node's response (0x581..0x5FF); errors as decode_sdo_request, and
/// value_out_of_range for the block responses (scs 5, 6) and scs 7.
[[nodiscard]] CodecStatus decode_sdo_response(const can::Frame& frame,
                                              SdoMessage& message) noexcept;

}  // namespace handrig::canopen
