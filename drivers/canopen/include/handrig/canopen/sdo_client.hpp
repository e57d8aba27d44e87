#pragma once
// The SDO client's state machine (CiA 301), the mirror of SdoServer: the caller starts an upload
// (read) or a download (write) of one entry of one server, sends the request frame it is given,
// and passes every frame it receives to on_response(), which says what to send next and when the
// transfer is over. Expedited when the value fits in 4 bytes, segmented otherwise, both ways;
// block transfer is not implemented. No socket and no clock: the caller decides when the server
// has been silent too long (`on_timeout`). Nothing is allocated after construction; the value
// travels through the client's own buffer, sized once.
//
// One client runs one transfer at a time (CiA 301: one SDO channel carries one transfer). A
// master that talks to several servers at once keeps one client per server.

#include <cstdint>
#include <memory>
#include <span>

#include "handrig/can/frame.hpp"
#include "handrig/canopen/codec_status.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/sdo.hpp"

namespace handrig::canopen {

/// What one call did.
enum class SdoClientOutcome : std::uint8_t {
  /// No request: not a response of this transfer's server (`status` wrong_id or bad_node_id),
  /// a malformed one (wrong_format, wrong_length: CiA 301 gives it no answer, so the transfer
  /// waits on and the caller's timeout ends it), or no transfer in progress. The transfer in
  /// progress, if any, is unchanged. From on_timeout: no transfer in progress.
  ignored,
  request,            ///< `request` holds the next frame of a segmented transfer: send it
  completed,          ///< the transfer is done: the value was written, or value() holds it
  aborted_by_server,  ///< the server aborted with `abort_code`; the client is idle, nothing to send
  /// The client aborts with `abort_code`: `request` holds the abort frame, send it; the client
  /// is idle.
  aborted_by_client,
};

struct SdoClientStep {
  SdoClientOutcome outcome{SdoClientOutcome::ignored};
  /// The response's decode status (ok for on_timeout and for a response of the wrong command,
  /// value_out_of_range for a command specifier no response has, e.g. a block response).
  CodecStatus status{CodecStatus::ok};
  /// The abort received (aborted_by_server) or sent (aborted_by_client); 0 otherwise.
  std::uint32_t abort_code{0};
  /// The transfer's entry (whatever entry a server's abort names).
  SdoMultiplexer multiplexer{};

  [[nodiscard]] constexpr bool has_request() const noexcept {
    return outcome == SdoClientOutcome::request || outcome == SdoClientOutcome::aborted_by_client;
  }
};

class SdoClient {
 public:
  /// A client for values of up to `max_value_size` bytes (its transfer buffer, allocated here).
  /// Throws std::invalid_argument if it is 0.
  explicit SdoClient(std::uint32_t max_value_size);

  /// Starts reading `multiplexer` of `server`: fills `request` (COB-ID 0x600 + server) with the
  /// initiate upload. value_out_of_range (request untouched, no transfer started) while a
  /// transfer is in progress or for an invalid server node id.
  [[nodiscard]] CodecStatus start_upload(NodeId server, SdoMultiplexer multiplexer,
                                         can::Frame& request) noexcept;
  /// Starts writing `value` (copied into the client's buffer: the caller's span need not live
  /// on) to `multiplexer` of `server`: fills `request` with the initiate download, expedited for
  /// 1..4 bytes, segmented with the size indicated above. value_out_of_range (request
  /// untouched) while busy, for an invalid server, or for a value that is empty (an expedited
  /// frame cannot carry 0 bytes, and no entry of the protocol has an empty value to write) or
  /// longer than max_value_size.
  [[nodiscard]] CodecStatus start_download(NodeId server, SdoMultiplexer multiplexer,
                                           std::span<const std::uint8_t> value,
                                           can::Frame& request) noexcept;

  /// Handles one received frame; frames other than the server's responses (0x580 + server) are
  /// ignored, so a caller may pass every frame it receives. Writes `request` only when
  /// step.has_request().
  ///
  /// Protocol decisions: a response that does not continue the transfer (another command, an
  /// initiate naming another entry, a block response) makes the client abort with
  /// sdo_abort::command_specifier_not_valid; a segment whose toggle is not the one expected,
  /// with toggle_bit_not_alternated; an upload longer than max_value_size, with
  /// length_too_high (at the initiate if its size says so, else at the segment that passes
  /// it); an upload whose segments disagree with the size the server indicated, with
  /// length_mismatch. A server's abort ends the transfer whatever entry it names (a server that
  /// lost the transfer names 0:0).
  SdoClientStep on_response(const can::Frame& response, can::Frame& request) noexcept;

  /// The caller's clock says the server has not answered in time (CiA 301 fixes no SDO timeout;
  /// it is the application's). Aborts the transfer with sdo_abort::protocol_timed_out:
  /// `request` is the abort frame to send. Ignored when idle.
  SdoClientStep on_timeout(can::Frame& request) noexcept;

  /// Abandons the transfer in progress without a frame (e.g. the channel failed, so an abort
  /// could not be sent either). The client is idle afterwards.
  void reset() noexcept;

  /// The value the last upload completed with (valid until the next start); empty otherwise.
  [[nodiscard]] std::span<const std::uint8_t> value() const noexcept;
  [[nodiscard]] bool busy() const noexcept { return state_ != State::idle; }
  /// The server of the transfer in progress or last run.
  [[nodiscard]] NodeId server() const noexcept { return server_; }
  [[nodiscard]] std::uint32_t max_value_size() const noexcept { return capacity_; }

 private:
  enum class State : std::uint8_t {
    idle,
    upload_initiate,    ///< initiate upload sent, its response expected
    upload_segment,     ///< upload segment request sent, the segment expected
    download_initiate,  ///< initiate download sent, its acknowledgement expected
    download_segment,   ///< download segment sent, its acknowledgement expected
  };

  SdoClientStep upload_initiated(const SdoMessage& response, CodecStatus status,
                                 can::Frame& request) noexcept;
  SdoClientStep upload_segment(const SdoMessage& response, CodecStatus status,
                               can::Frame& request) noexcept;
  SdoClientStep download_acknowledged(CodecStatus status, can::Frame& request) noexcept;
  /// Builds the next download segment from offset_ and sends it (outcome request).
  SdoClientStep send_download_segment(CodecStatus status, can::Frame& request) noexcept;
  SdoClientStep send_upload_segment_request(CodecStatus status, can::Frame& request) noexcept;
  SdoClientStep abort(std::uint32_t code, CodecStatus status, can::Frame& request) noexcept;
  SdoClientStep emit(const SdoMessage& message, CodecStatus status, can::Frame& request) noexcept;
  [[nodiscard]] bool can_start(NodeId server) const noexcept;

  std::unique_ptr<std::uint8_t[]> buffer_{};
  std::uint32_t capacity_{0};  ///< bytes buffer_ holds: the largest value, in bytes

  // The transfer in progress.
  State state_{State::idle};
  NodeId server_{};
  SdoMultiplexer multiplexer_{};
  bool toggle_{false};          ///< the toggle of the segment (request) last sent
  bool size_indicated_{false};  ///< upload: the server gave the size
  std::uint32_t size_{0};       ///< upload: the size indicated; download: the value's length
  std::uint32_t offset_{0};     ///< bytes received (upload) or sent (download) so far
  bool last_sent_{false};       ///< download: the segment last sent was the last one
  std::uint32_t value_length_{0};  ///< bytes of the completed upload in buffer_
};

}  // namespace handrig::canopen
