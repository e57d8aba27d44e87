#pragma once
// A blocking SDO client over a can::Channel, for set-up code and tools (the master's boot-up,
// `rig sdo`, `rig scan`): one call runs one whole transfer, sending each request and waiting
// for its response with channel.receive(timeout). NOT for the cyclic path: a call blocks for up
// to the response timeout per frame. The protocol is canopen::SdoClient's; this adds the
// channel, the clock and the timeout.
//
// Frames that arrive while a call waits and are not its response (another node's boot-up
// message or heartbeat, an EMCY, a bus event) are handed to the frame observer, so a caller
// that is also watching the bus loses none of them.

#include <chrono>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <system_error>

#include "handrig/can/channel.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/sdo.hpp"
#include "handrig/canopen/sdo_client.hpp"

namespace handrig::nodes {

/// How one transfer ended. Exactly one of: ok(), an abort (the server's, or the client's own:
/// `client_abort`), a timeout, a channel error.
struct SdoResult {
  /// The SDO abort code, 0 if none. With client_abort false the server sent it; with
  /// client_abort true this side aborted (the server answered something that does not fit the
  /// transfer, or an upload did not fit the caller's buffer: length_too_high) and sent it.
  std::uint32_t abort_code{0};
  bool client_abort{false};
  /// The server did not answer within the response timeout; the requester sent it an abort
  /// with sdo_abort::protocol_timed_out (abort_code stays 0: the server refused nothing).
  bool timed_out{false};
  /// The channel failed to send or receive; the transfer was dropped without an abort frame.
  std::error_code channel_error{};
  /// Bytes transferred: the value's length (an upload: also when it did not fit `out`).
  std::uint32_t length{0};

  [[nodiscard]] bool ok() const noexcept {
    return abort_code == 0 && !timed_out && !channel_error;
  }
  /// For people: "ok", "SDO abort 0x06020000 (object does not exist in the object
  /// dictionary)", with " sent by the client" for the client's own, "no SDO response in time
  /// (timeout)", "CAN channel error: ...".
  [[nodiscard]] std::string describe() const;
};

class SdoRequester {
 public:
  /// `channel` must outlive the requester. `response_timeout`: how long to wait for each
  /// response (CiA 301 fixes none; a device answers in well under 10 ms, a tool may wait 1 s);
  /// must be positive. `max_value_size`: the longest value, in bytes, a transfer carries (the
  /// client's buffer, allocated here). Throws std::invalid_argument for a non-positive timeout
  /// or a zero size.
  SdoRequester(can::Channel& channel, std::chrono::nanoseconds response_timeout,
               std::uint32_t max_value_size);

  /// Reads an entry into `out`; result.length is the value's length. A value longer than
  /// `out` (but within max_value_size) is not copied: abort_code length_too_high, client_abort
  /// (one longer than max_value_size is aborted on the bus with the same code). An invalid
  /// node throws std::invalid_argument: a caller's mistake, not the bus's.
  SdoResult upload(canopen::NodeId node, canopen::SdoMultiplexer multiplexer,
                   std::span<std::uint8_t> out);
  /// Writes `value` (1..max_value_size bytes; otherwise std::invalid_argument, as for an
  /// invalid node) to an entry.
  SdoResult download(canopen::NodeId node, canopen::SdoMultiplexer multiplexer,
                     std::span<const std::uint8_t> value);

  /// Receives every frame and bus event that arrives during a call and is not its response;
  /// an empty function drops them.
  void set_frame_observer(std::function<void(const can::Received&)> observer);

  [[nodiscard]] std::chrono::nanoseconds response_timeout() const noexcept { return timeout_; }

 private:
  /// Sends `request` and runs the transfer to its end.
  SdoResult run(const can::Frame& first_request);

  can::Channel* channel_{nullptr};
  std::chrono::nanoseconds timeout_{0};
  canopen::SdoClient client_;
  std::function<void(const can::Received&)> observer_{};
};

}  // namespace handrig::nodes
