#pragma once
// The SDO server's state machine (CiA 301): one request frame in, at most one response frame
// out, serving an ObjectDictionary it does not own. Expedited and segmented upload and
// download; block transfer is not implemented (its requests are refused with
// sdo_abort::command_specifier_not_valid). No socket and no clock: the caller passes the
// frames addressed to the node and says when a transfer has been idle too long
// (`on_timeout`). Nothing is allocated after construction.

#include <cstdint>
#include <memory>

#include "handrig/can/frame.hpp"
#include "handrig/canopen/codec_status.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/object_dictionary.hpp"
#include "handrig/canopen/sdo.hpp"

namespace handrig::canopen {

enum class SdoServerState : std::uint8_t {
  idle,
  segmented_download,  ///< initiate download acknowledged, segments expected
  segmented_upload,    ///< initiate upload answered, segment requests expected
};

/// What one call did.
enum class SdoOutcome : std::uint8_t {
  /// No response: not an SDO request to this node (`status` wrong_id or bad_node_id), or a
  /// malformed one (wrong_format, wrong_length), which CiA 301 gives no answer to; the
  /// transfer in progress, if any, is unchanged. From on_timeout: no transfer in progress.
  ignored,
  responded,       ///< `response` holds the next frame of a segmented transfer
  completed,       ///< `response` completes a transfer: the value was written, or its last segment sent
  aborted,         ///< `response` is an abort transfer with `abort_code`; the server is idle
  abort_received,  ///< the client aborted (`abort_code` is its code): transfer dropped, no response
};

struct SdoServerStep {
  SdoOutcome outcome{SdoOutcome::ignored};
  /// The request's decode status (ok for on_timeout).
  CodecStatus status{CodecStatus::ok};
  /// The abort sent (aborted) or received (abort_received); 0 otherwise.
  std::uint32_t abort_code{0};
  /// The entry the call concerned (the transfer's for segments).
  SdoMultiplexer multiplexer{};

  [[nodiscard]] constexpr bool has_response() const noexcept {
    return outcome == SdoOutcome::responded || outcome == SdoOutcome::completed ||
           outcome == SdoOutcome::aborted;
  }
};

class SdoServer {
 public:
  /// The server of `node`, serving `dictionary` (which must outlive it). Allocates its transfer
  /// buffer here, dictionary.largest_entry_size() bytes (at least 4). Throws
  /// std::invalid_argument for an invalid node id.
  SdoServer(NodeId node, ObjectDictionary& dictionary);

  /// Handles one received frame. Frames that are not this node's SDO requests (0x600 + node)
  /// are ignored, so a node may pass every frame it receives. Writes `response` (COB-ID
  /// 0x580 + node) only when step.has_response().
  ///
  /// Protocol decisions beyond the codecs: a segment request with no transfer in progress, a
  /// block request, command specifier 7, and any request that does not continue the transfer
  /// in progress (a new initiate included) are answered with
  /// sdo_abort::command_specifier_not_valid, naming the transfer's entry if one was in progress,
  /// and leave the server idle: the client then starts afresh, knowing the old transfer ended.
  /// CANopenNode's server behaves the same way (checked in its 301/CO_SDOserver.c: an
  /// unexpected command in a segmented state aborts with CO_SDO_AB_CMD, a frame whose DLC is
  /// not 8 is ignored, and a client's abort makes it idle without an answer).
  SdoServerStep on_request(const can::Frame& request, can::Frame& response) noexcept;

  /// The caller's clock says the transfer in progress has waited too long for the client's next
  /// request (the SDO timeout is the application's choice; CiA 301 fixes none). Aborts it
  /// with sdo_abort::protocol_timed_out; ignored when idle.
  SdoServerStep on_timeout(can::Frame& response) noexcept;

  [[nodiscard]] SdoServerState state() const noexcept { return state_; }
  [[nodiscard]] NodeId node() const noexcept { return node_; }
  /// Bytes the transfer buffer holds (the dictionary's largest entry, at least 4).
  [[nodiscard]] std::uint32_t buffer_size() const noexcept { return buffer_size_; }

 private:
  SdoServerStep initiate_download(const SdoMessage& request, can::Frame& response) noexcept;
  SdoServerStep download_segment(const SdoMessage& request, can::Frame& response) noexcept;
  SdoServerStep initiate_upload(const SdoMessage& request, can::Frame& response) noexcept;
  SdoServerStep upload_segment(const SdoMessage& request, can::Frame& response) noexcept;
  /// Checks a complete value against the entry and writes it; 0 or the abort code.
  std::uint32_t check_and_write(SdoMultiplexer multiplexer, const SdoEntry& entry,
                                const std::uint8_t* value, std::uint32_t length) noexcept;
  SdoServerStep abort(SdoMultiplexer multiplexer, std::uint32_t code, CodecStatus status,
                      can::Frame& response) noexcept;
  SdoServerStep respond(const SdoMessage& message, SdoOutcome outcome,
                        can::Frame& response) noexcept;

  NodeId node_{};
  ObjectDictionary* dictionary_{nullptr};
  std::unique_ptr<std::uint8_t[]> buffer_{};
  std::uint32_t buffer_size_{0};

  // The transfer in progress.
  SdoServerState state_{SdoServerState::idle};
  SdoMultiplexer multiplexer_{};
  SdoEntry entry_{};
  bool toggle_{false};          ///< the toggle the next segment must carry
  bool size_indicated_{false};  ///< download: the initiate gave the size
  std::uint32_t size_{0};       ///< download: the size indicated; upload: the value's length
  std::uint32_t offset_{0};     ///< bytes received (download) or sent (upload) so far
};

}  // namespace handrig::canopen
