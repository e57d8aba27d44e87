#include "handrig/nodes/sdo_requester.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace handrig::nodes {

std::string SdoResult::describe() const {
  if (channel_error) return "CAN channel error: " + channel_error.message();
  if (timed_out) return "no SDO response in time (timeout)";
  if (abort_code != 0) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%08X", static_cast<unsigned>(abort_code));
    std::string text = std::string{"SDO abort "} + code + " (" +
                       canopen::describe_sdo_abort(abort_code) + ")";
    if (client_abort) text += " sent by the client";
    return text;
  }
  return "ok";
}

SdoRequester::SdoRequester(can::Channel& channel, std::chrono::nanoseconds response_timeout,
                           std::uint32_t max_value_size)
    : channel_{&channel}, timeout_{response_timeout}, client_{max_value_size} {
  if (timeout_ <= std::chrono::nanoseconds::zero()) {
    throw std::invalid_argument("SdoRequester: response_timeout must be positive");
  }
}

void SdoRequester::set_frame_observer(std::function<void(const can::Received&)> observer) {
  observer_ = std::move(observer);
}

SdoResult SdoRequester::upload(canopen::NodeId node, canopen::SdoMultiplexer multiplexer,
                               std::span<std::uint8_t> out) {
  if (!canopen::is_valid(node)) {
    throw std::invalid_argument("SdoRequester::upload: node id must be in 1..127");
  }
  can::Frame request{};
  if (client_.start_upload(node, multiplexer, request) != canopen::CodecStatus::ok) {
    throw std::logic_error("SdoRequester::upload: the client is busy");  // cannot happen: run() ends every transfer
  }
  SdoResult result = run(request);
  if (!result.ok()) return result;
  const std::span<const std::uint8_t> value = client_.value();
  result.length = static_cast<std::uint32_t>(value.size());
  if (value.size() > out.size()) {
    result.abort_code = canopen::sdo_abort::length_too_high;
    result.client_abort = true;
    return result;
  }
  std::copy(value.begin(), value.end(), out.begin());
  return result;
}

SdoResult SdoRequester::download(canopen::NodeId node, canopen::SdoMultiplexer multiplexer,
                                 std::span<const std::uint8_t> value) {
  if (!canopen::is_valid(node)) {
    throw std::invalid_argument("SdoRequester::download: node id must be in 1..127");
  }
  if (value.empty() || value.size() > client_.max_value_size()) {
    throw std::invalid_argument("SdoRequester::download: the value must be 1.." +
                                std::to_string(client_.max_value_size()) + " bytes, not " +
                                std::to_string(value.size()));
  }
  can::Frame request{};
  if (client_.start_download(node, multiplexer, value, request) != canopen::CodecStatus::ok) {
    throw std::logic_error("SdoRequester::download: the client is busy");
  }
  SdoResult result = run(request);
  if (result.ok()) result.length = static_cast<std::uint32_t>(value.size());
  return result;
}

SdoResult SdoRequester::run(const can::Frame& first_request) {
  using Clock = std::chrono::steady_clock;
  SdoResult result{};
  can::Frame request = first_request;
  for (;;) {
    if (const std::error_code error = channel_->send(request)) {
      client_.reset();
      result.channel_error = error;
      return result;
    }
    // Each request gets the whole timeout for its response; frames that are not it do not
    // extend it.
    const Clock::time_point deadline = Clock::now() + timeout_;
    bool answered = false;
    while (!answered) {
      const auto remaining = std::max(std::chrono::nanoseconds::zero(),
                                      std::chrono::nanoseconds{deadline - Clock::now()});
      can::Received received{};
      const std::error_code error = remaining == std::chrono::nanoseconds::zero()
                                        ? std::make_error_code(std::errc::timed_out)
                                        : channel_->receive(received, remaining);
      if (error == std::errc::timed_out) {
        can::Frame abort{};
        (void)client_.on_timeout(abort);
        // Best effort: tell the server, so that it does not wait for its own timeout.
        (void)channel_->send(abort);
        result.timed_out = true;
        return result;
      }
      if (error) {
        client_.reset();
        result.channel_error = error;
        return result;
      }
      if (received.kind != can::Received::Kind::frame || received.own_message) {
        if (observer_) observer_(received);
        continue;
      }
      const canopen::SdoClientStep step = client_.on_response(received.frame, request);
      switch (step.outcome) {
        case canopen::SdoClientOutcome::ignored:
          if (observer_) observer_(received);
          break;
        case canopen::SdoClientOutcome::request: answered = true; break;
        case canopen::SdoClientOutcome::completed: return result;
        case canopen::SdoClientOutcome::aborted_by_server:
          result.abort_code = step.abort_code;
          return result;
        case canopen::SdoClientOutcome::aborted_by_client:
          result.abort_code = step.abort_code;
          result.client_abort = true;
          if (const std::error_code send_error = channel_->send(request)) {
            result.channel_error = send_error;  // the abort did not go out either
          }
          return result;
      }
    }
  }
}

}  // namespace handrig::nodes
