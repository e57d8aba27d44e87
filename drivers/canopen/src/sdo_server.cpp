#include "handrig/canopen/sdo_server.hpp"

#include <algorithm>
#include <span>
#include <stdexcept>

namespace handrig::canopen {
namespace {

// The integer an entry's little-endian bytes hold, sign extended for the integerN types.
std::int64_t integer_value(SdoDataType type, const std::uint8_t* bytes) noexcept {
  const std::uint32_t size = fixed_size(type);
  std::uint64_t raw = 0;
  for (std::uint32_t i = 0; i < size; ++i) raw |= static_cast<std::uint64_t>(bytes[i]) << (8U * i);
  if (is_signed(type)) {
    const std::uint64_t sign = std::uint64_t{1} << (8U * size - 1U);
    // (raw ^ sign) - sign sign-extends; well defined in unsigned, then reinterpreted (C++20).
    return static_cast<std::int64_t>((raw ^ sign) - sign);
  }
  return static_cast<std::int64_t>(raw);
}

bool readable(SdoAccess access) noexcept { return access != SdoAccess::write_only; }
bool writable(SdoAccess access) noexcept {
  return access == SdoAccess::write_only || access == SdoAccess::read_write;
}

// A download's announced or counted length against the entry: 0 or the abort code.
std::uint32_t check_length(const SdoEntry& entry, std::uint32_t length) noexcept {
  if (is_integer(entry.type)) {
    if (length > fixed_size(entry.type)) return sdo_abort::length_too_high;
    if (length < fixed_size(entry.type)) return sdo_abort::length_too_low;
    return 0;
  }
  return length > entry.max_size ? sdo_abort::length_too_high : 0;
}

}  // namespace

SdoServer::SdoServer(NodeId node, ObjectDictionary& dictionary)
    : node_{node}, dictionary_{&dictionary} {
  if (!is_valid(node_)) throw std::invalid_argument("SdoServer: node id must be in 1..127");
  buffer_size_ = std::max<std::uint32_t>(dictionary.largest_entry_size(), kSdoExpeditedMax);
  buffer_ = std::make_unique<std::uint8_t[]>(buffer_size_);
}

SdoServerStep SdoServer::respond(const SdoMessage& message, SdoOutcome outcome,
                                 can::Frame& response) noexcept {
  SdoMessage out = message;
  out.node = node_;
  can::Frame frame{};
  if (encode_sdo_response(out, frame) != CodecStatus::ok) {
    // Cannot happen for the messages built below; answer rather than fall silent.
    return abort(multiplexer_, sdo_abort::general_error, CodecStatus::ok, response);
  }
  response = frame;
  SdoServerStep step{};
  step.outcome = outcome;
  step.multiplexer = message.multiplexer;
  return step;
}

SdoServerStep SdoServer::abort(SdoMultiplexer multiplexer, std::uint32_t code, CodecStatus status,
                               can::Frame& response) noexcept {
  state_ = SdoServerState::idle;
  SdoMessage message{};
  message.node = node_;
  message.command = SdoCommand::abort_transfer;
  message.multiplexer = multiplexer;
  message.abort_code = code;
  can::Frame frame{};
  (void)encode_sdo_response(message, frame);  // an abort always encodes: node checked at set-up
  response = frame;
  return SdoServerStep{SdoOutcome::aborted, status, code, multiplexer};
}

SdoServerStep SdoServer::on_request(const can::Frame& request, can::Frame& response) noexcept {
  SdoMessage message{};
  const CodecStatus status = decode_sdo_request(request, message);
  if (status == CodecStatus::wrong_id || status == CodecStatus::bad_node_id) {
    return SdoServerStep{SdoOutcome::ignored, status, 0, {}};
  }
  if (status == CodecStatus::ok && message.node != node_) {
    return SdoServerStep{SdoOutcome::ignored, CodecStatus::wrong_id, 0, {}};
  }
  // From here on the frame carries this node's SDO request identifier.
  if (request.id != cob_id(FunctionCode::sdo_rx, node_)) {
    return SdoServerStep{SdoOutcome::ignored, CodecStatus::wrong_id, 0, {}};
  }
  if (status == CodecStatus::wrong_format || status == CodecStatus::wrong_length) {
    return SdoServerStep{SdoOutcome::ignored, status, 0, {}};
  }
  const bool in_transfer = state_ != SdoServerState::idle;
  if (status != CodecStatus::ok) {  // command specifier 7
    const SdoMultiplexer named =
        in_transfer ? multiplexer_
                    : SdoMultiplexer{static_cast<std::uint16_t>(request.data[1] | (request.data[2] << 8U)),
                                     request.data[3]};
    return abort(named, sdo_abort::command_specifier_not_valid, status, response);
  }
  if (message.command == SdoCommand::abort_transfer) {
    state_ = SdoServerState::idle;
    return SdoServerStep{SdoOutcome::abort_received, status, message.abort_code,
                         message.multiplexer};
  }
  switch (state_) {
    case SdoServerState::idle:
      switch (message.command) {
        case SdoCommand::initiate_download: return initiate_download(message, response);
        case SdoCommand::initiate_upload: return initiate_upload(message, response);
        case SdoCommand::block_download:
        case SdoCommand::block_upload:
          return abort(message.multiplexer, sdo_abort::command_specifier_not_valid, status,
                       response);
        default:  // a segment with no transfer in progress
          return abort(SdoMultiplexer{}, sdo_abort::command_specifier_not_valid, status,
                       response);
      }
    case SdoServerState::segmented_download:
      if (message.command == SdoCommand::download_segment) return download_segment(message, response);
      break;
    case SdoServerState::segmented_upload:
      if (message.command == SdoCommand::upload_segment) return upload_segment(message, response);
      break;
  }
  return abort(multiplexer_, sdo_abort::command_specifier_not_valid, status, response);
}

SdoServerStep SdoServer::on_timeout(can::Frame& response) noexcept {
  if (state_ == SdoServerState::idle) return SdoServerStep{};
  return abort(multiplexer_, sdo_abort::protocol_timed_out, CodecStatus::ok, response);
}

std::uint32_t SdoServer::check_and_write(SdoMultiplexer multiplexer, const SdoEntry& entry,
                                         const std::uint8_t* value,
                                         std::uint32_t length) noexcept {
  if (const std::uint32_t code = check_length(entry, length); code != 0) return code;
  if (is_integer(entry.type)) {
    const std::int64_t number = integer_value(entry.type, value);
    if (number > entry.max_value) return sdo_abort::value_too_high;
    if (number < entry.min_value) return sdo_abort::value_too_low;
  }
  return dictionary_->write(multiplexer, std::span<const std::uint8_t>{value, length});
}

SdoServerStep SdoServer::initiate_download(const SdoMessage& request,
                                           can::Frame& response) noexcept {
  SdoEntry entry{};
  if (const std::uint32_t code = dictionary_->find(request.multiplexer, entry); code != 0) {
    return abort(request.multiplexer, code, CodecStatus::ok, response);
  }
  if (!writable(entry.access)) {
    return abort(request.multiplexer, sdo_abort::write_of_read_only, CodecStatus::ok, response);
  }
  SdoMessage ack{};
  ack.command = SdoCommand::initiate_download;
  ack.multiplexer = request.multiplexer;
  if (request.expedited) {
    // Without the size the 4 bytes are "unspecified": an integer takes its own size from them,
    // a variable entry all 4.
    std::uint32_t length = request.data_length;
    if (!request.size_indicated && is_integer(entry.type)) length = fixed_size(entry.type);
    const std::uint32_t code =
        check_and_write(request.multiplexer, entry, request.data.data(), length);
    if (code != 0) return abort(request.multiplexer, code, CodecStatus::ok, response);
    return respond(ack, SdoOutcome::completed, response);
  }
  if (request.size_indicated) {
    if (const std::uint32_t code = check_length(entry, request.size); code != 0) {
      return abort(request.multiplexer, code, CodecStatus::ok, response);
    }
  }
  state_ = SdoServerState::segmented_download;
  multiplexer_ = request.multiplexer;
  entry_ = entry;
  toggle_ = false;
  size_indicated_ = request.size_indicated;
  size_ = request.size;
  offset_ = 0;
  return respond(ack, SdoOutcome::responded, response);
}

SdoServerStep SdoServer::download_segment(const SdoMessage& request,
                                          can::Frame& response) noexcept {
  if (request.toggle != toggle_) {
    return abort(multiplexer_, sdo_abort::toggle_bit_not_alternated, CodecStatus::ok, response);
  }
  const std::uint32_t end = offset_ + request.data_length;
  // More than the entry holds (or than the client announced) fails at once, before the buffer.
  if (end > capacity(entry_) || end > buffer_size_) {
    return abort(multiplexer_, sdo_abort::length_too_high, CodecStatus::ok, response);
  }
  if (size_indicated_ && end > size_) {
    return abort(multiplexer_, sdo_abort::length_mismatch, CodecStatus::ok, response);
  }
  std::copy_n(request.data.begin(), request.data_length, buffer_.get() + offset_);
  offset_ = end;
  SdoMessage ack{};
  ack.command = SdoCommand::download_segment;
  ack.toggle = toggle_;
  ack.multiplexer = multiplexer_;
  toggle_ = !toggle_;
  if (!request.last_segment) return respond(ack, SdoOutcome::responded, response);
  if (size_indicated_ && offset_ != size_) {
    return abort(multiplexer_, sdo_abort::length_mismatch, CodecStatus::ok, response);
  }
  const std::uint32_t code = check_and_write(multiplexer_, entry_, buffer_.get(), offset_);
  if (code != 0) return abort(multiplexer_, code, CodecStatus::ok, response);
  state_ = SdoServerState::idle;
  return respond(ack, SdoOutcome::completed, response);
}

SdoServerStep SdoServer::initiate_upload(const SdoMessage& request, can::Frame& response) noexcept {
  SdoEntry entry{};
  if (const std::uint32_t code = dictionary_->find(request.multiplexer, entry); code != 0) {
    return abort(request.multiplexer, code, CodecStatus::ok, response);
  }
  if (!readable(entry.access)) {
    return abort(request.multiplexer, sdo_abort::read_of_write_only, CodecStatus::ok, response);
  }
  // The value is read once, here, so that a segmented upload sends one consistent snapshot.
  std::uint32_t length = 0;
  const std::uint32_t code = dictionary_->read(
      request.multiplexer, std::span<std::uint8_t>{buffer_.get(), buffer_size_}, length);
  if (code != 0) return abort(request.multiplexer, code, CodecStatus::ok, response);
  // A dictionary that reports more than its entry holds, or an integer of the wrong size, is
  // broken: say so rather than send it.
  if (length > capacity(entry) || length > buffer_size_ ||
      (is_integer(entry.type) && length != fixed_size(entry.type))) {
    return abort(request.multiplexer, sdo_abort::general_error, CodecStatus::ok, response);
  }
  SdoMessage answer{};
  answer.command = SdoCommand::initiate_upload;
  answer.multiplexer = request.multiplexer;
  answer.size_indicated = true;
  if (length >= 1 && length <= kSdoExpeditedMax) {
    answer.expedited = true;
    answer.data_length = static_cast<std::uint8_t>(length);
    std::copy_n(buffer_.get(), length, answer.data.begin());
    return respond(answer, SdoOutcome::completed, response);
  }
  // 0 bytes cannot go expedited (n counts at most 3 unused bytes): segmented, one empty segment.
  answer.size = length;
  state_ = SdoServerState::segmented_upload;
  multiplexer_ = request.multiplexer;
  entry_ = entry;
  toggle_ = false;
  size_ = length;
  offset_ = 0;
  return respond(answer, SdoOutcome::responded, response);
}

SdoServerStep SdoServer::upload_segment(const SdoMessage& request, can::Frame& response) noexcept {
  if (request.toggle != toggle_) {
    return abort(multiplexer_, sdo_abort::toggle_bit_not_alternated, CodecStatus::ok, response);
  }
  const std::uint32_t remaining = size_ - offset_;
  const auto count = static_cast<std::uint8_t>(std::min<std::uint32_t>(remaining, kSdoSegmentMax));
  SdoMessage segment{};
  segment.command = SdoCommand::upload_segment;
  segment.multiplexer = multiplexer_;
  segment.toggle = toggle_;
  segment.data_length = count;
  segment.last_segment = count == remaining;
  std::copy_n(buffer_.get() + offset_, count, segment.data.begin());
  offset_ += count;
  toggle_ = !toggle_;
  if (!segment.last_segment) return respond(segment, SdoOutcome::responded, response);
  state_ = SdoServerState::idle;
  return respond(segment, SdoOutcome::completed, response);
}

}  // namespace handrig::canopen
