#include "handrig/canopen/sdo_client.hpp"

#include <algorithm>
#include <stdexcept>

namespace handrig::canopen {

SdoClient::SdoClient(std::uint32_t max_value_size) : capacity_{max_value_size} {
  if (capacity_ == 0) {
    throw std::invalid_argument("SdoClient: max_value_size must be at least 1 byte");
  }
  buffer_ = std::make_unique<std::uint8_t[]>(capacity_);
}

bool SdoClient::can_start(NodeId server) const noexcept {
  return state_ == State::idle && is_valid(server);
}

CodecStatus SdoClient::start_upload(NodeId server, SdoMultiplexer multiplexer,
                                    can::Frame& request) noexcept {
  if (!can_start(server)) return CodecStatus::value_out_of_range;
  SdoMessage message{};
  message.node = server;
  message.command = SdoCommand::initiate_upload;
  message.multiplexer = multiplexer;
  can::Frame frame{};
  if (const CodecStatus status = encode_sdo_request(message, frame); status != CodecStatus::ok) {
    return status;  // cannot happen for a valid node; keeps the output untouched if it does
  }
  request = frame;
  state_ = State::upload_initiate;
  server_ = server;
  multiplexer_ = multiplexer;
  toggle_ = false;
  size_indicated_ = false;
  size_ = 0;
  offset_ = 0;
  value_length_ = 0;
  return CodecStatus::ok;
}

CodecStatus SdoClient::start_download(NodeId server, SdoMultiplexer multiplexer,
                                      std::span<const std::uint8_t> value,
                                      can::Frame& request) noexcept {
  if (!can_start(server) || value.empty() || value.size() > capacity_) {
    return CodecStatus::value_out_of_range;
  }
  const auto length = static_cast<std::uint32_t>(value.size());
  SdoMessage message{};
  message.node = server;
  message.command = SdoCommand::initiate_download;
  message.multiplexer = multiplexer;
  message.size_indicated = true;  // always: the server can then refuse a wrong length at once
  if (length <= kSdoExpeditedMax) {
    message.expedited = true;
    message.data_length = static_cast<std::uint8_t>(length);
    std::copy_n(value.begin(), length, message.data.begin());
  } else {
    message.size = length;
  }
  can::Frame frame{};
  if (const CodecStatus status = encode_sdo_request(message, frame); status != CodecStatus::ok) {
    return status;
  }
  std::copy_n(value.begin(), length, buffer_.get());
  request = frame;
  state_ = State::download_initiate;
  server_ = server;
  multiplexer_ = multiplexer;
  toggle_ = false;
  size_indicated_ = true;
  size_ = length;
  offset_ = 0;
  last_sent_ = false;
  value_length_ = 0;
  return CodecStatus::ok;
}

SdoClientStep SdoClient::emit(const SdoMessage& message, CodecStatus status,
                              can::Frame& request) noexcept {
  SdoMessage out = message;
  out.node = server_;
  can::Frame frame{};
  if (encode_sdo_request(out, frame) != CodecStatus::ok) {
    // Cannot happen for the messages built here; end the transfer rather than fall silent.
    return abort(sdo_abort::general_error, status, request);
  }
  request = frame;
  return SdoClientStep{SdoClientOutcome::request, status, 0, multiplexer_};
}

SdoClientStep SdoClient::abort(std::uint32_t code, CodecStatus status, can::Frame& request) noexcept {
  state_ = State::idle;
  SdoMessage message{};
  message.node = server_;
  message.command = SdoCommand::abort_transfer;
  message.multiplexer = multiplexer_;
  message.abort_code = code;
  can::Frame frame{};
  (void)encode_sdo_request(message, frame);  // an abort always encodes: the server was checked
  request = frame;
  return SdoClientStep{SdoClientOutcome::aborted_by_client, status, code, multiplexer_};
}

SdoClientStep SdoClient::on_response(const can::Frame& response, can::Frame& request) noexcept {
  SdoMessage message{};
  const CodecStatus status = decode_sdo_response(response, message);
  if (status == CodecStatus::wrong_id || status == CodecStatus::bad_node_id) {
    return SdoClientStep{SdoClientOutcome::ignored, status, 0, multiplexer_};
  }
  // From here on the frame is some server's SDO response; only this transfer's server counts.
  if (state_ == State::idle || response.id != cob_id(FunctionCode::sdo_tx, server_)) {
    const CodecStatus why = state_ == State::idle ? status : CodecStatus::wrong_id;
    return SdoClientStep{SdoClientOutcome::ignored, why, 0, multiplexer_};
  }
  if (status == CodecStatus::wrong_format || status == CodecStatus::wrong_length) {
    return SdoClientStep{SdoClientOutcome::ignored, status, 0, multiplexer_};
  }
  if (status != CodecStatus::ok) {  // a block response or scs 7: nothing this client asked for
    return abort(sdo_abort::command_specifier_not_valid, status, request);
  }
  if (message.command == SdoCommand::abort_transfer) {
    state_ = State::idle;
    return SdoClientStep{SdoClientOutcome::aborted_by_server, status, message.abort_code,
                         multiplexer_};
  }
  switch (state_) {
    case State::upload_initiate:
      if (message.command == SdoCommand::initiate_upload &&
          message.multiplexer == multiplexer_) {
        return upload_initiated(message, status, request);
      }
      break;
    case State::upload_segment:
      if (message.command == SdoCommand::upload_segment) {
        return upload_segment(message, status, request);
      }
      break;
    case State::download_initiate:
      if (message.command == SdoCommand::initiate_download &&
          message.multiplexer == multiplexer_) {
        return download_acknowledged(status, request);
      }
      break;
    case State::download_segment:
      if (message.command == SdoCommand::download_segment) {
        if (message.toggle != toggle_) {
          return abort(sdo_abort::toggle_bit_not_alternated, status, request);
        }
        return download_acknowledged(status, request);
      }
      break;
    case State::idle: break;  // handled above
  }
  return abort(sdo_abort::command_specifier_not_valid, status, request);
}

SdoClientStep SdoClient::upload_initiated(const SdoMessage& response, CodecStatus status,
                                          can::Frame& request) noexcept {
  if (response.expedited) {
    // data_length is 1..4 with the size indicated, 4 ("unspecified") without.
    if (response.data_length > capacity_) {
      return abort(sdo_abort::length_too_high, status, request);
    }
    std::copy_n(response.data.begin(), response.data_length, buffer_.get());
    value_length_ = response.data_length;
    state_ = State::idle;
    return SdoClientStep{SdoClientOutcome::completed, status, 0, multiplexer_};
  }
  if (response.size_indicated && response.size > capacity_) {
    return abort(sdo_abort::length_too_high, status, request);  // refused before any segment
  }
  size_indicated_ = response.size_indicated;
  size_ = response.size;
  offset_ = 0;
  toggle_ = false;
  state_ = State::upload_segment;
  return send_upload_segment_request(status, request);
}

SdoClientStep SdoClient::send_upload_segment_request(CodecStatus status,
                                                     can::Frame& request) noexcept {
  SdoMessage segment_request{};
  segment_request.command = SdoCommand::upload_segment;
  segment_request.toggle = toggle_;
  return emit(segment_request, status, request);
}

SdoClientStep SdoClient::upload_segment(const SdoMessage& response, CodecStatus status,
                                        can::Frame& request) noexcept {
  if (response.toggle != toggle_) {
    return abort(sdo_abort::toggle_bit_not_alternated, status, request);
  }
  const std::uint32_t end = offset_ + response.data_length;
  if (end > capacity_) return abort(sdo_abort::length_too_high, status, request);
  if (size_indicated_ && (end > size_ || (response.last_segment && end != size_))) {
    return abort(sdo_abort::length_mismatch, status, request);
  }
  std::copy_n(response.data.begin(), response.data_length, buffer_.get() + offset_);
  offset_ = end;
  if (response.last_segment) {
    value_length_ = offset_;
    state_ = State::idle;
    return SdoClientStep{SdoClientOutcome::completed, status, 0, multiplexer_};
  }
  toggle_ = !toggle_;
  return send_upload_segment_request(status, request);
}

SdoClientStep SdoClient::download_acknowledged(CodecStatus status, can::Frame& request) noexcept {
  // The initiate's acknowledgement of an expedited download, or that of the last segment, ends it.
  const bool expedited = state_ == State::download_initiate && size_ <= kSdoExpeditedMax;
  if (expedited || (state_ == State::download_segment && last_sent_)) {
    state_ = State::idle;
    return SdoClientStep{SdoClientOutcome::completed, status, 0, multiplexer_};
  }
  if (state_ == State::download_initiate) {
    toggle_ = false;  // the first segment carries t = 0
    state_ = State::download_segment;
  } else {
    toggle_ = !toggle_;
  }
  return send_download_segment(status, request);
}

SdoClientStep SdoClient::send_download_segment(CodecStatus status, can::Frame& request) noexcept {
  const std::uint32_t remaining = size_ - offset_;
  const auto count = static_cast<std::uint8_t>(std::min<std::uint32_t>(remaining, kSdoSegmentMax));
  SdoMessage segment{};
  segment.command = SdoCommand::download_segment;
  segment.toggle = toggle_;
  segment.data_length = count;
  segment.last_segment = count == remaining;
  std::copy_n(buffer_.get() + offset_, count, segment.data.begin());
  offset_ += count;
  last_sent_ = segment.last_segment;
  return emit(segment, status, request);
}

SdoClientStep SdoClient::on_timeout(can::Frame& request) noexcept {
  if (state_ == State::idle) return SdoClientStep{SdoClientOutcome::ignored, CodecStatus::ok, 0, multiplexer_};
  return abort(sdo_abort::protocol_timed_out, CodecStatus::ok, request);
}

void SdoClient::reset() noexcept { state_ = State::idle; }

std::span<const std::uint8_t> SdoClient::value() const noexcept {
  return std::span<const std::uint8_t>{buffer_.get(), value_length_};
}

}  // namespace handrig::canopen
