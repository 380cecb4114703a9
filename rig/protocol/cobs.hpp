#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker): removes every zero byte from a frame so that
// a single 0x00 can delimit frames on a byte stream. A receiver that joins mid-stream or sees
// garbage resynchronises at the next zero. Overhead is one byte per 254 plus the delimiter.
// Freestanding: caller-supplied buffers, no allocation.

#include <stddef.h>
#include <stdint.h>

namespace timerig::rig::protocol {

/// Worst-case encoded size of `n` raw bytes (without the delimiter).
constexpr size_t cobs_max_encoded_size(size_t n) { return n + n / 254 + 1; }

/// Encodes `length` bytes into `out` (capacity `capacity`). Returns the encoded length, or 0 when
/// `out` is too small. The output contains no zero byte; the caller appends the delimiter.
constexpr size_t cobs_encode(const uint8_t* in, size_t length, uint8_t* out, size_t capacity) {
  if (capacity < cobs_max_encoded_size(length)) {
    return 0;
  }
  size_t code_at = 0;  // where the current block's length code goes
  size_t write = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < length; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = write++;
      code = 1;
      continue;
    }
    out[write++] = in[i];
    ++code;
    if (code == 0xFF) {
      out[code_at] = code;
      code_at = write++;
      code = 1;
    }
  }
  out[code_at] = code;
  return write;
}

/// Decodes `length` COBS bytes (delimiter excluded) into `out`. Returns the decoded length, or -1 on
/// a malformed block (a zero inside, a length code running past the end) or too small an `out`.
constexpr long cobs_decode(const uint8_t* in, size_t length, uint8_t* out, size_t capacity) {
  size_t read = 0;
  size_t write = 0;
  while (read < length) {
    const uint8_t code = in[read++];
    if (code == 0 || read + code - 1 > length) {
      return -1;
    }
    for (uint8_t k = 1; k < code; ++k) {
      const uint8_t byte = in[read++];
      if (byte == 0 || write >= capacity) {
        return -1;
      }
      out[write++] = byte;
    }
    // A block shorter than 254 data bytes stands for a zero, except at the very end.
    if (code != 0xFF && read < length) {
      if (write >= capacity) {
        return -1;
      }
      out[write++] = 0;
    }
  }
  return static_cast<long>(write);
}

}  // namespace timerig::rig::protocol
