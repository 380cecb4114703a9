// libFuzzer target for the rig protocol's parser. Two views of each input:
//  1. a byte stream from the link: the decoder must never crash, never accept a frame whose length
//     differs from its type's, and every frame it accepts must re-encode to bytes it accepts again
//     with the same content;
//  2. a payload: encode it as a frame of the input's first byte's type, and the decoder must give
//     it back exactly (or reject it with bad_length/unknown_type, never bad_crc).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "rig/protocol/protocol.hpp"

using namespace timerig::rig::protocol;

namespace {

void check(bool ok) {
  if (!ok) {
    std::abort();
  }
}

void stream_view(const std::uint8_t* data, std::size_t size) {
  FrameDecoder decoder;
  for (std::size_t i = 0; i < size; ++i) {
    if (decoder.push(data[i]) != FrameDecoder::Result::frame) {
      continue;
    }
    const Frame& f = decoder.frame();
    check(expected_payload_size(f.type) == static_cast<int>(f.payload_length));
    std::uint8_t wire[kMaxWireFrame];
    const std::size_t n = encode_raw_frame(static_cast<std::uint8_t>(f.type), f.seq, f.payload, f.payload_length, wire,
                                           sizeof wire, f.version);
    check(n > 0 && n <= kMaxWireFrame);
    Frame again;
    check(decode_frame(wire, n - 1, again) == ErrorCode::none);
    check(again.seq == f.seq && again.type == f.type && again.payload_length == f.payload_length);
    check(std::memcmp(again.payload, f.payload, f.payload_length) == 0);
  }
}

void payload_view(const std::uint8_t* data, std::size_t size) {
  if (size < 3) {
    return;
  }
  const std::uint8_t type = data[0];
  const auto seq = static_cast<std::uint16_t>(data[1] | (data[2] << 8U));
  const std::uint8_t* payload = data + 3;
  const std::size_t length = size - 3;
  std::uint8_t wire[kMaxWireFrame];
  const std::size_t n = encode_raw_frame(type, seq, payload, length, wire, sizeof wire);
  if (length > kMaxPayload) {
    check(n == 0);
    return;
  }
  check(n > 0 && wire[n - 1] == 0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    check(wire[i] != 0);
  }
  Frame f;
  const ErrorCode e = decode_frame(wire, n - 1, f);
  check(f.seq == seq);
  if (e == ErrorCode::none) {
    check(f.payload_length == length && std::memcmp(f.payload, payload, length) == 0);
  } else {
    check(e == ErrorCode::bad_length || e == ErrorCode::unknown_type);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stream_view(data, size);
  payload_view(data, size);
  return 0;
}
