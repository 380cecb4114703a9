#pragma once
// Frames of the rig protocol on a byte stream:
//
//   COBS( version u8 | type u8 | seq u16 LE | payload | CRC-32 LE over everything before it ) 0x00
//
// Each side numbers the frames it sends (seq, wrapping), so the receiver sees losses as gaps; replies
// name the request they answer in their payload. The largest frame, delimiter included, fits one
// 64-byte USB HID report, so the HID link never splits a frame. Zero bytes between frames (HID
// report padding, a leading delimiter to resynchronise) are empty frames and ignored.
//
// Freestanding: fixed buffers, no allocation, no exceptions.

#include <stddef.h>
#include <stdint.h>

#include "rig/protocol/cobs.hpp"
#include "rig/protocol/crc32.hpp"
#include "rig/protocol/messages.hpp"

namespace timerig::rig::protocol {

inline constexpr size_t kHeaderSize = 4;
inline constexpr size_t kCrcSize = 4;
inline constexpr size_t kMaxPayload = 48;
inline constexpr size_t kMaxRawFrame = kHeaderSize + kMaxPayload + kCrcSize;
/// Largest frame on the wire, COBS overhead and delimiter included.
inline constexpr size_t kMaxWireFrame = cobs_max_encoded_size(kMaxRawFrame) + 1;
static_assert(kMaxWireFrame <= 64, "a frame must fit one USB HID report");
static_assert(sizeof(Identify) <= kMaxPayload && sizeof(TimesyncResponse) <= kMaxPayload &&
              sizeof(Status) <= kMaxPayload && sizeof(SchedulePulse) <= kMaxPayload);

/// A decoded, checked frame.
struct Frame {
  uint8_t version = 0;
  MsgType type = MsgType::hello;
  uint16_t seq = 0;
  uint8_t payload_length = 0;
  uint8_t payload[kMaxPayload] = {};

  /// Copies the payload into `msg` when this frame carries a Msg. Returns false otherwise.
  template <class Msg>
  bool get(Msg& msg) const {
    if (type != Msg::kType || payload_length != payload_size<Msg>()) {
      return false;
    }
    if constexpr (payload_size<Msg>() > 0) {
      __builtin_memcpy(&msg, payload, sizeof(Msg));
    }
    return true;
  }
};

/// Encodes a frame with an arbitrary payload. Returns the bytes written (delimiter included), or 0
/// when the payload is too large or `out` too small.
constexpr size_t encode_raw_frame(uint8_t type, uint16_t seq, const uint8_t* payload, size_t payload_length,
                                  uint8_t* out, size_t capacity, uint8_t version = kProtocolVersion) {
  if (payload_length > kMaxPayload) {
    return 0;
  }
  uint8_t raw[kMaxRawFrame] = {};
  raw[0] = version;
  raw[1] = type;
  raw[2] = static_cast<uint8_t>(seq & 0xFFU);
  raw[3] = static_cast<uint8_t>(seq >> 8U);
  for (size_t i = 0; i < payload_length; ++i) {
    raw[kHeaderSize + i] = payload[i];
  }
  const size_t body = kHeaderSize + payload_length;
  const uint32_t crc = crc32(raw, body);
  for (size_t i = 0; i < kCrcSize; ++i) {
    raw[body + i] = static_cast<uint8_t>(crc >> (8U * i));
  }
  if (capacity < 1) {
    return 0;
  }
  const size_t encoded = cobs_encode(raw, body + kCrcSize, out, capacity - 1);
  if (encoded == 0) {
    return 0;
  }
  out[encoded] = 0;
  return encoded + 1;
}

/// Encodes one message. `out` needs kMaxWireFrame bytes.
template <class Msg>
size_t encode_message(const Msg& msg, uint16_t seq, uint8_t* out, size_t capacity) {
  uint8_t payload[sizeof(Msg)] = {};
  if constexpr (payload_size<Msg>() > 0) {
    __builtin_memcpy(payload, &msg, sizeof(Msg));
  }
  return encode_raw_frame(static_cast<uint8_t>(Msg::kType), seq, payload, payload_size<Msg>(), out, capacity);
}

/// Checks one COBS-encoded frame (delimiter excluded) and unpacks it into `frame`.
/// On failure `frame.seq`/`frame.type` hold what could be read of the header (kUnknownSeq/0 if none).
inline ErrorCode decode_frame(const uint8_t* encoded, size_t length, Frame& frame) {
  frame.seq = kUnknownSeq;
  frame.type = static_cast<MsgType>(0);
  frame.payload_length = 0;
  if (length > cobs_max_encoded_size(kMaxRawFrame)) {
    return ErrorCode::oversized;
  }
  uint8_t raw[kMaxRawFrame] = {};
  const long decoded = cobs_decode(encoded, length, raw, sizeof raw);
  if (decoded < 0) {
    return ErrorCode::bad_cobs;
  }
  const auto n = static_cast<size_t>(decoded);
  if (n < kHeaderSize + kCrcSize) {
    return ErrorCode::truncated;
  }
  const size_t body = n - kCrcSize;
  uint32_t wire_crc = 0;
  for (size_t i = 0; i < kCrcSize; ++i) {
    wire_crc |= static_cast<uint32_t>(raw[body + i]) << (8U * i);
  }
  if (crc32(raw, body) != wire_crc) {
    return ErrorCode::bad_crc;
  }
  // From here on the header is trustworthy: errors can name the offending request.
  frame.version = raw[0];
  frame.type = static_cast<MsgType>(raw[1]);
  frame.seq = static_cast<uint16_t>(raw[2] | (raw[3] << 8U));
  if (frame.version != kProtocolVersion) {
    return ErrorCode::bad_version;
  }
  const int expected = expected_payload_size(frame.type);
  if (expected < 0) {
    return ErrorCode::unknown_type;
  }
  const size_t payload_length = body - kHeaderSize;
  if (payload_length != static_cast<size_t>(expected)) {
    return ErrorCode::bad_length;
  }
  frame.payload_length = static_cast<uint8_t>(payload_length);
  for (size_t i = 0; i < payload_length; ++i) {
    frame.payload[i] = raw[kHeaderSize + i];
  }
  return ErrorCode::none;
}

/// Splits a byte stream at its delimiters and checks each frame. Feed bytes as they arrive; every
/// delimiter that closes a non-empty frame yields a result. Bytes past the largest frame are
/// dropped until the next delimiter, which then reports `oversized`.
class FrameDecoder {
 public:
  enum class Result : uint8_t { pending, frame, error };

  /// Consumes one byte. On `frame` the checked frame is in frame(); on `error`, error() says why.
  Result push(uint8_t byte) {
    if (byte != 0) {
      if (length_ < sizeof buffer_) {
        buffer_[length_++] = byte;
      } else {
        overflowed_ = true;
      }
      return Result::pending;
    }
    if (length_ == 0 && !overflowed_) {
      return Result::pending;  // an empty frame: padding or a resynchronising delimiter
    }
    const bool overflowed = overflowed_;
    const size_t length = length_;
    length_ = 0;
    overflowed_ = false;
    if (overflowed) {
      frame_.seq = kUnknownSeq;
      frame_.type = static_cast<MsgType>(0);
      error_ = ErrorCode::oversized;
      return Result::error;
    }
    error_ = decode_frame(buffer_, length, frame_);
    return error_ == ErrorCode::none ? Result::frame : Result::error;
  }

  /// Forgets a partial frame (after a link reset).
  void clear() {
    length_ = 0;
    overflowed_ = false;
  }
  [[nodiscard]] bool in_frame() const { return length_ != 0 || overflowed_; }
  [[nodiscard]] const Frame& frame() const { return frame_; }
  [[nodiscard]] ErrorCode error() const { return error_; }

 private:
  uint8_t buffer_[cobs_max_encoded_size(kMaxRawFrame)] = {};
  size_t length_ = 0;
  bool overflowed_ = false;
  Frame frame_{};
  ErrorCode error_ = ErrorCode::none;
};

}  // namespace timerig::rig::protocol
