#include "handrig/canopen/sdo.hpp"

#include "handrig/canopen/detail/bytes.hpp"

namespace handrig::canopen {
namespace {

// Command specifiers, byte 0 bits 7..5 (CiA 301 SDO protocols).
namespace ccs {  // client -> server
constexpr std::uint8_t download_segment = 0;
constexpr std::uint8_t initiate_download = 1;
constexpr std::uint8_t initiate_upload = 2;
constexpr std::uint8_t upload_segment = 3;
constexpr std::uint8_t block_upload = 5;
constexpr std::uint8_t block_download = 6;
}  // namespace ccs
namespace scs {  // server -> client
constexpr std::uint8_t upload_segment = 0;
constexpr std::uint8_t download_segment = 1;
constexpr std::uint8_t initiate_upload = 2;
constexpr std::uint8_t initiate_download = 3;
}  // namespace scs
constexpr std::uint8_t kAbortCs = 4;

// Initiate: bits 3..2 n (bytes of d without data; valid only if e and s), bit 1 e, bit 0 s.
// Segment: bit 4 t, bits 3..1 n (bytes of the 7 without data), bit 0 c.
constexpr std::uint8_t kToggleBit = 0x10;
constexpr std::uint8_t kExpeditedBit = 0x02;
constexpr std::uint8_t kSizeBit = 0x01;
constexpr std::uint8_t kLastSegmentBit = 0x01;

constexpr std::uint8_t command_byte(std::uint8_t cs) noexcept {
  return static_cast<std::uint8_t>(cs << 5U);
}

bool frame_id_of(const can::Frame& frame, FunctionCode function, NodeId& node) noexcept {
  if (frame.id > 0x7FFU ||
      (frame.id & kFunctionCodeMask) != static_cast<std::uint32_t>(function)) {
    return false;
  }
  node = NodeId{static_cast<std::uint8_t>(frame.id & kNodeIdMask)};
  return is_valid(node);
}

void put_multiplexer(detail::Payload& data, SdoMultiplexer multiplexer) noexcept {
  detail::put_u16(data, 1, multiplexer.index);
  detail::put_u8(data, 3, multiplexer.sub_index);
}
SdoMultiplexer get_multiplexer(const detail::Payload& data) noexcept {
  return SdoMultiplexer{detail::get_u16(data, 1), data[3]};
}

// The initiate layout that carries a value: the download request and the upload response.
bool put_initiate_with_value(const SdoMessage& message, std::uint8_t cs,
                             detail::Payload& data) noexcept {
  std::uint8_t byte0 = command_byte(cs);
  if (message.expedited) {
    byte0 |= kExpeditedBit;
    if (message.size_indicated) {
      if (message.data_length == 0 || message.data_length > kSdoExpeditedMax) return false;
      byte0 |= static_cast<std::uint8_t>(kSizeBit |
                                         ((kSdoExpeditedMax - message.data_length) << 2U));
    } else if (message.data_length != kSdoExpeditedMax) {
      return false;  // without the size the frame carries 4 bytes, all of them d
    }
    for (std::size_t i = 0; i < message.data_length; ++i) data[4 + i] = message.data[i];
  } else if (message.size_indicated) {
    byte0 |= kSizeBit;
    detail::put_u32(data, 4, message.size);
  }
  data[0] = byte0;
  put_multiplexer(data, message.multiplexer);
  return true;
}

void get_initiate_with_value(const detail::Payload& data, SdoMessage& message) noexcept {
  message.multiplexer = get_multiplexer(data);
  message.expedited = (data[0] & kExpeditedBit) != 0;
  message.size_indicated = (data[0] & kSizeBit) != 0;
  if (message.expedited) {
    message.data_length = message.size_indicated
                              ? static_cast<std::uint8_t>(kSdoExpeditedMax - ((data[0] >> 2U) & 0x03U))
                              : kSdoExpeditedMax;
    for (std::size_t i = 0; i < message.data_length; ++i) message.data[i] = data[4 + i];
  } else if (message.size_indicated) {
    message.size = detail::get_u32(data, 4);
  }
}

// The segment layout that carries data: the download request and the upload response.
bool put_segment_with_data(const SdoMessage& message, std::uint8_t cs,
                           detail::Payload& data) noexcept {
  if (message.data_length > kSdoSegmentMax) return false;
  std::uint8_t byte0 = command_byte(cs);
  if (message.toggle) byte0 |= kToggleBit;
  byte0 |= static_cast<std::uint8_t>((kSdoSegmentMax - message.data_length) << 1U);
  if (message.last_segment) byte0 |= kLastSegmentBit;
  data[0] = byte0;
  for (std::size_t i = 0; i < message.data_length; ++i) data[1 + i] = message.data[i];
  return true;
}

void get_segment_with_data(const detail::Payload& data, SdoMessage& message) noexcept {
  message.toggle = (data[0] & kToggleBit) != 0;
  message.last_segment = (data[0] & kLastSegmentBit) != 0;
  message.data_length = static_cast<std::uint8_t>(kSdoSegmentMax - ((data[0] >> 1U) & 0x07U));
  for (std::size_t i = 0; i < message.data_length; ++i) message.data[i] = data[1 + i];
}

void put_abort(const SdoMessage& message, detail::Payload& data) noexcept {
  data[0] = command_byte(kAbortCs);
  put_multiplexer(data, message.multiplexer);
  detail::put_u32(data, 4, message.abort_code);
}

CodecStatus check_frame(const can::Frame& frame, FunctionCode function, NodeId& node) noexcept {
  if (!frame_id_of(frame, function, node)) return CodecStatus::wrong_id;
  if (!detail::has_format(frame, false)) return CodecStatus::wrong_format;
  if (frame.len != kSdoFrameLength) return CodecStatus::wrong_length;
  return CodecStatus::ok;
}

}  // namespace

CodecStatus encode_sdo_request(const SdoMessage& message, can::Frame& frame) noexcept {
  if (!is_valid(message.node)) return CodecStatus::bad_node_id;
  can::Frame out =
      detail::make_frame(cob_id(FunctionCode::sdo_rx, message.node), false, kSdoFrameLength);
  switch (message.command) {
    case SdoCommand::initiate_download:
      if (!put_initiate_with_value(message, ccs::initiate_download, out.data)) {
        return CodecStatus::value_out_of_range;
      }
      break;
    case SdoCommand::download_segment:
      if (!put_segment_with_data(message, ccs::download_segment, out.data)) {
        return CodecStatus::value_out_of_range;
      }
      break;
    case SdoCommand::initiate_upload:
      out.data[0] = command_byte(ccs::initiate_upload);
      put_multiplexer(out.data, message.multiplexer);
      break;
    case SdoCommand::upload_segment:
      out.data[0] = static_cast<std::uint8_t>(command_byte(ccs::upload_segment) |
                                              (message.toggle ? kToggleBit : 0U));
      break;
    case SdoCommand::abort_transfer: put_abort(message, out.data); break;
    case SdoCommand::block_download:
    case SdoCommand::block_upload:
    default: return CodecStatus::value_out_of_range;
  }
  frame = out;
  return CodecStatus::ok;
}

CodecStatus decode_sdo_request(const can::Frame& frame, SdoMessage& message) noexcept {
  NodeId node{};
  const CodecStatus checked = check_frame(frame, FunctionCode::sdo_rx, node);
  if (checked != CodecStatus::ok) return checked;
  SdoMessage decoded{};
  decoded.node = node;
  const auto cs = static_cast<std::uint8_t>(frame.data[0] >> 5U);
  switch (cs) {
    case ccs::initiate_download:
      decoded.command = SdoCommand::initiate_download;
      get_initiate_with_value(frame.data, decoded);
      break;
    case ccs::download_segment:
      decoded.command = SdoCommand::download_segment;
      get_segment_with_data(frame.data, decoded);
      break;
    case ccs::initiate_upload:
      decoded.command = SdoCommand::initiate_upload;
      decoded.multiplexer = get_multiplexer(frame.data);
      break;
    case ccs::upload_segment:
      decoded.command = SdoCommand::upload_segment;
      decoded.toggle = (frame.data[0] & kToggleBit) != 0;
      break;
    case kAbortCs:
      decoded.command = SdoCommand::abort_transfer;
      decoded.multiplexer = get_multiplexer(frame.data);
      decoded.abort_code = detail::get_u32(frame.data, 4);
      break;
    case ccs::block_upload:
    case ccs::block_download:
      // Bytes 1..3 are the multiplexer in the block initiate requests; in the other block
      // sub-commands they are not, but the server refuses all of them alike.
      decoded.command =
          cs == ccs::block_upload ? SdoCommand::block_upload : SdoCommand::block_download;
      decoded.multiplexer = get_multiplexer(frame.data);
      decoded.block_command_byte = frame.data[0];
      break;
    default: return CodecStatus::value_out_of_range;  // ccs 7: no such command
  }
  message = decoded;
  return CodecStatus::ok;
}

CodecStatus encode_sdo_response(const SdoMessage& message, can::Frame& frame) noexcept {
  if (!is_valid(message.node)) return CodecStatus::bad_node_id;
  can::Frame out =
      detail::make_frame(cob_id(FunctionCode::sdo_tx, message.node), false, kSdoFrameLength);
  switch (message.command) {
    case SdoCommand::initiate_upload:
      if (!put_initiate_with_value(message, scs::initiate_upload, out.data)) {
        return CodecStatus::value_out_of_range;
      }
      break;
    case SdoCommand::upload_segment:
      if (!put_segment_with_data(message, scs::upload_segment, out.data)) {
        return CodecStatus::value_out_of_range;
      }
      break;
    case SdoCommand::initiate_download:
      out.data[0] = command_byte(scs::initiate_download);
      put_multiplexer(out.data, message.multiplexer);
      break;
    case SdoCommand::download_segment:
      out.data[0] = static_cast<std::uint8_t>(command_byte(scs::download_segment) |
                                              (message.toggle ? kToggleBit : 0U));
      break;
    case SdoCommand::abort_transfer: put_abort(message, out.data); break;
    case SdoCommand::block_download:
    case SdoCommand::block_upload:
    default: return CodecStatus::value_out_of_range;
  }
  frame = out;
  return CodecStatus::ok;
}

CodecStatus decode_sdo_response(const can::Frame& frame, SdoMessage& message) noexcept {
  NodeId node{};
  const CodecStatus checked = check_frame(frame, FunctionCode::sdo_tx, node);
  if (checked != CodecStatus::ok) return checked;
  SdoMessage decoded{};
  decoded.node = node;
  switch (static_cast<std::uint8_t>(frame.data[0] >> 5U)) {
    case scs::initiate_upload:
      decoded.command = SdoCommand::initiate_upload;
      get_initiate_with_value(frame.data, decoded);
      break;
    case scs::upload_segment:
      decoded.command = SdoCommand::upload_segment;
      get_segment_with_data(frame.data, decoded);
      break;
    case scs::initiate_download:
      decoded.command = SdoCommand::initiate_download;
      decoded.multiplexer = get_multiplexer(frame.data);
      break;
    case scs::download_segment:
      decoded.command = SdoCommand::download_segment;
      decoded.toggle = (frame.data[0] & kToggleBit) != 0;
      break;
    case kAbortCs:
      decoded.command = SdoCommand::abort_transfer;
      decoded.multiplexer = get_multiplexer(frame.data);
      decoded.abort_code = detail::get_u32(frame.data, 4);
      break;
    default: return CodecStatus::value_out_of_range;  // block responses (5, 6) and 7
  }
  message = decoded;
  return CodecStatus::ok;
}

const char* describe_sdo_abort(std::uint32_t code) noexcept {
  // CiA 301 v4.2.0, table "SDO abort codes" (the same texts as python-canopen's
  // SdoAbortedError.CODES, which quotes it).
  switch (code) {
    case sdo_abort::toggle_bit_not_alternated: return "toggle bit not alternated";
    case sdo_abort::protocol_timed_out: return "SDO protocol timed out";
    case sdo_abort::command_specifier_not_valid:
      return "client/server command specifier not valid or unknown";
    case 0x05040002: return "invalid block size (block mode only)";
    case 0x05040003: return "invalid sequence number (block mode only)";
    case 0x05040004: return "CRC error (block mode only)";
    case 0x05040005: return "out of memory";
    case sdo_abort::unsupported_access: return "unsupported access to an object";
    case sdo_abort::read_of_write_only: return "attempt to read a write only object";
    case sdo_abort::write_of_read_only: return "attempt to write a read only object";
    case sdo_abort::object_does_not_exist: return "object does not exist in the object dictionary";
    case 0x06040041: return "object cannot be mapped to the PDO";
    case 0x06040042:
      return "the number and length of the objects to be mapped would exceed PDO length";
    case 0x06040043: return "general parameter incompatibility reason";
    case 0x06040047: return "general internal incompatibility in the device";
    case 0x06060000: return "access failed due to a hardware error";
    case sdo_abort::length_mismatch:
      return "data type does not match, length of service parameter does not match";
    case sdo_abort::length_too_high:
      return "data type does not match, length of service parameter too high";
    case sdo_abort::length_too_low:
      return "data type does not match, length of service parameter too low";
    case sdo_abort::sub_index_does_not_exist: return "sub-index does not exist";
    case sdo_abort::value_range_exceeded: return "invalid value for parameter (download only)";
    case sdo_abort::value_too_high: return "value of parameter written too high (download only)";
    case sdo_abort::value_too_low: return "value of parameter written too low (download only)";
    case 0x06090036: return "maximum value is less than minimum value";
    case 0x060A0023: return "resource not available: SDO connection";
    case sdo_abort::general_error: return "general error";
    case 0x08000020: return "data cannot be transferred or stored to the application";
    case 0x08000021:
      return "data cannot be transferred or stored to the application because of local control";
    case 0x08000022:
      return "data cannot be transferred or stored to the application because of the present "
             "device state";
    case 0x08000023:
      return "object dictionary dynamic generation fails or no object dictionary is present";
    case 0x08000024: return "no data available";
    default: return "unknown abort code";
  }
}

}  // namespace handrig::canopen
