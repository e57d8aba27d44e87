// libFuzzer target: SdoServer over a small dictionary, fed a sequence of frames. The last byte
// also says after which of the first 8 frames the caller reports a timeout (bit i: after frame
// i); it is the last, not the first, so that the shared seeds' frames stay aligned.
// Besides "no crash, no UB" (ASan watches the transfer buffer): every response is one valid
// SDO response of this node, only requests to this node are answered, an abort leaves the
// server idle, and the stored values keep their declared lengths.
#include <array>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "handrig/canopen/sdo_server.hpp"
using namespace handrig::canopen;
using handrig::can::Frame;

namespace {

void require_response(const Frame& frame, const SdoServerStep& step) {
  SdoMessage decoded{};
  fuzz::require(decode_sdo_response(frame, decoded) == CodecStatus::ok);
  fuzz::require(frame.id == 0x585);
  fuzz::require((decoded.command == SdoCommand::abort_transfer) ==
                (step.outcome == SdoOutcome::aborted));
  if (step.outcome == SdoOutcome::aborted) fuzz::require(decoded.abort_code == step.abort_code);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  if (size == 0) return 0;
  std::array<std::uint8_t, 4> device_type{0x92, 0x01, 0x02, 0x00};
  std::array<std::uint8_t, 2> heartbeat{0x64, 0x00};
  std::array<std::uint8_t, 2> limited{0, 0};
  std::array<std::uint8_t, 1> command{0};
  std::array<std::uint8_t, 20> name{'h', 'a', 'n', 'd', 'r', 'i', 'g'};
  std::uint32_t name_length{7};
  std::array<std::uint8_t, 40> blob{};
  std::uint32_t blob_length{0};
  const std::array<BufferEntry, 6> table{{
      {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, device_type},
      {{0x1017, 0}, {SdoDataType::unsigned16, SdoAccess::read_write}, heartbeat},
      {{0x2002, 0}, {SdoDataType::integer16, SdoAccess::read_write, 0, -100, 100}, limited},
      {{0x2001, 0}, {SdoDataType::unsigned8, SdoAccess::write_only}, command},
      {{0x1008, 0}, {SdoDataType::visible_string, SdoAccess::read_write, 20}, name, &name_length},
      {{0x2000, 0}, {SdoDataType::domain, SdoAccess::read_write, 40}, blob, &blob_length},
  }};
  BufferObjectDictionary dictionary{table};
  SdoServer server{NodeId{5}, dictionary};

  const std::uint8_t timeouts = bytes[size - 1];
  std::size_t at = 0;
  for (unsigned i = 0; at < size; ++i) {
    std::size_t consumed = 0;
    const Frame frame = fuzz::frame_from_bytes(bytes + at, size - at, consumed);
    at += consumed == 0 ? 1 : consumed;
    Frame response{};
    const SdoServerStep step = server.on_request(frame, response);
    if (step.has_response()) {
      fuzz::require(frame.id == 0x605 && !frame.extended);
      require_response(response, step);
    }
    if (step.outcome == SdoOutcome::aborted || step.outcome == SdoOutcome::completed ||
        step.outcome == SdoOutcome::abort_received) {
      fuzz::require(server.state() == SdoServerState::idle);
    }
    if (i < 8 && (timeouts & (1U << i)) != 0) {
      const bool busy = server.state() != SdoServerState::idle;
      const SdoServerStep timed_out = server.on_timeout(response);
      fuzz::require(timed_out.has_response() == busy);
      if (busy) {
        require_response(response, timed_out);
        fuzz::require(timed_out.abort_code == sdo_abort::protocol_timed_out);
      }
      fuzz::require(server.state() == SdoServerState::idle);
    }
    fuzz::require(name_length <= name.size() && blob_length <= blob.size());
  }
  return 0;
}
