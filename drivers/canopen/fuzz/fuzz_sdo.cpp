// libFuzzer target: decode_sdo_request and decode_sdo_response. SDO reserved bits and bytes
// are ignored on receipt (CiA 301), so a decoded frame need not re-encode to the same bytes;
// instead its re-encoding must decode to the same message, on the same identifier.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "handrig/canopen/sdo.hpp"
using namespace handrig::canopen;
using handrig::can::Frame;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const Frame frame = fuzz::frame_from_bytes(bytes, size);
  SdoMessage request{};
  if (decode_sdo_request(frame, request) == CodecStatus::ok) {
    Frame again{};
    const CodecStatus encoded = encode_sdo_request(request, again);
    const bool block = request.command == SdoCommand::block_download ||
                       request.command == SdoCommand::block_upload;
    fuzz::require(encoded == (block ? CodecStatus::value_out_of_range : CodecStatus::ok));
    if (!block) {
      SdoMessage twice{};
      fuzz::require(decode_sdo_request(again, twice) == CodecStatus::ok);
      fuzz::require(twice == request);
      fuzz::require(again.id == frame.id && again.len == kSdoFrameLength);
    }
  }
  SdoMessage response{};
  if (decode_sdo_response(frame, response) == CodecStatus::ok) {
    Frame again{};
    fuzz::require(encode_sdo_response(response, again) == CodecStatus::ok);
    SdoMessage twice{};
    fuzz::require(decode_sdo_response(again, twice) == CodecStatus::ok);
    fuzz::require(twice == response);
    fuzz::require(again.id == frame.id && again.len == kSdoFrameLength);
  }
  return 0;
}
