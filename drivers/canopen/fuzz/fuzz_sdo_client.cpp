// libFuzzer target: SdoClient fed a sequence of frames as the server's responses. Whenever the
// client is idle it starts the transfer the next frame would answer (a download if that frame
// decodes as an initiate download response, else an upload, of the entry bytes 1..3 name; a
// download's length is 1 + byte 4 mod 48, so that values longer than the client's 40 bytes
// are tried too), so the shared seeds' whole transfers play out. The last byte says after
// which of the first 8 frames the caller reports a timeout (bit i: after frame i), as in
// fuzz_sdo_server.
// Besides "no crash, no UB" (ASan watches the transfer buffer): every frame the client asks to
// send is one valid SDO request to its server; it says aborted_by_client exactly when that frame
// is an abort, with the code it reports; a transfer that ends leaves the client idle; an ignored
// frame changes nothing; the value never exceeds the buffer.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz_input.hpp"
#include "handrig/canopen/sdo_client.hpp"
using namespace handrig::canopen;
using handrig::can::Frame;

namespace {

constexpr NodeId kServer{5};
constexpr std::uint32_t kMaxValue = 40;

void require_request(const Frame& frame, const SdoClientStep& step) {
  SdoMessage decoded{};
  fuzz::require(decode_sdo_request(frame, decoded) == CodecStatus::ok);
  fuzz::require(frame.id == 0x605 && !frame.extended && !frame.fd && frame.len == 8);
  fuzz::require((decoded.command == SdoCommand::abort_transfer) ==
                (step.outcome == SdoClientOutcome::aborted_by_client));
  if (step.outcome == SdoClientOutcome::aborted_by_client) {
    fuzz::require(decoded.abort_code == step.abort_code);
  }
}

void start_next(SdoClient& client, const Frame& frame, std::span<const std::uint8_t> value) {
  SdoMessage peek{};
  const bool download = decode_sdo_response(frame, peek) == CodecStatus::ok &&
                        peek.command == SdoCommand::initiate_download;
  const SdoMultiplexer multiplexer{
      static_cast<std::uint16_t>(frame.data[1] | (frame.data[2] << 8U)), frame.data[3]};
  Frame request{};
  if (download) {
    const std::size_t length = 1U + frame.data[4] % 48U;
    const CodecStatus status =
        client.start_download(kServer, multiplexer, value.first(length), request);
    fuzz::require((status == CodecStatus::ok) == (length <= kMaxValue));
    fuzz::require(client.busy() == (status == CodecStatus::ok));
    if (status == CodecStatus::ok) {
      SdoMessage decoded{};
      fuzz::require(decode_sdo_request(request, decoded) == CodecStatus::ok);
      fuzz::require(decoded.command == SdoCommand::initiate_download);
      fuzz::require(decoded.expedited == (length <= kSdoExpeditedMax));
      return;
    }
  }
  fuzz::require(client.start_upload(kServer, multiplexer, request) == CodecStatus::ok);
  fuzz::require(client.busy());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  if (size == 0) return 0;
  SdoClient client{kMaxValue};
  std::array<std::uint8_t, 48> value{};
  for (std::size_t i = 0; i < value.size(); ++i) value[i] = static_cast<std::uint8_t>(i * 7U);

  const std::uint8_t timeouts = bytes[size - 1];
  std::size_t at = 0;
  for (unsigned i = 0; at < size; ++i) {
    std::size_t consumed = 0;
    const Frame frame = fuzz::frame_from_bytes(bytes + at, size - at, consumed);
    at += consumed == 0 ? 1 : consumed;
    if (!client.busy()) start_next(client, frame, value);
    Frame request{};
    const SdoClientStep step = client.on_response(frame, request);
    switch (step.outcome) {
      case SdoClientOutcome::ignored: fuzz::require(client.busy()); break;
      case SdoClientOutcome::request:
        fuzz::require(client.busy());
        require_request(request, step);
        break;
      case SdoClientOutcome::aborted_by_client:
        require_request(request, step);
        fuzz::require(!client.busy());
        break;
      case SdoClientOutcome::completed:
      case SdoClientOutcome::aborted_by_server: fuzz::require(!client.busy()); break;
    }
    if (step.outcome != SdoClientOutcome::ignored) {
      fuzz::require(frame.id == 0x585 && !frame.extended);
    }
    fuzz::require(client.value().size() <= kMaxValue);
    if (i < 8 && (timeouts & (1U << i)) != 0) {
      const bool busy = client.busy();
      const SdoClientStep timed_out = client.on_timeout(request);
      fuzz::require(timed_out.has_request() == busy);
      if (busy) {
        require_request(request, timed_out);
        fuzz::require(timed_out.abort_code == sdo_abort::protocol_timed_out);
      }
      fuzz::require(!client.busy());
    }
  }
  return 0;
}
