#include "drivers/camera/row_sums.hpp"

#include <array>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace timerig::drivers::camera {

namespace {
#if defined(__SSE2__)
std::uint64_t lanes64(__m128i v) {
  alignas(16) std::array<std::uint64_t, 2> out{};
  _mm_store_si128(reinterpret_cast<__m128i*>(out.data()), v);
  return out[0] + out[1];
}

std::int64_t lanes32(__m128i v) {
  alignas(16) std::array<std::int32_t, 4> out{};
  _mm_store_si128(reinterpret_cast<__m128i*>(out.data()), v);
  return static_cast<std::int64_t>(out[0]) + out[1] + out[2] + out[3];
}

std::uint64_t lanes32u(__m128i v) {
  alignas(16) std::array<std::uint32_t, 4> out{};
  _mm_store_si128(reinterpret_cast<__m128i*>(out.data()), v);
  return static_cast<std::uint64_t>(out[0]) + out[1] + out[2] + out[3];
}

__m128i load(const std::uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
#endif

unsigned raw10_pixel(const std::uint8_t* row, int q) {
  const std::uint8_t* group = row + static_cast<std::ptrdiff_t>(q / 4) * 5;
  const int i = q % 4;
  return (static_cast<unsigned>(group[i]) << 2) | ((group[4] >> (2 * i)) & 3U);
}
}  // namespace

std::uint64_t sum_u8(const std::uint8_t* p, int n) {
  std::uint64_t sum = 0;
  int i = 0;
#if defined(__SSE2__)
  __m128i acc = _mm_setzero_si128();
  const __m128i zero = _mm_setzero_si128();
  for (; i + 16 <= n; i += 16) {
    acc = _mm_add_epi64(acc, _mm_sad_epu8(load(p + i), zero));
  }
  sum = lanes64(acc);
#endif
  for (; i < n; ++i) {
    sum += p[i];
  }
  return sum;
}

std::uint64_t sum_u8_every_other(const std::uint8_t* p, int n) {
  std::uint64_t sum = 0;
  int k = 0;
#if defined(__SSE2__)
  // Sample k is byte 2k; a 16-byte load at sample k ends at byte 2k+15, which must not pass the
  // last sample's byte 2(n-1). Luma bytes add up in 16-bit lanes (two chains, so the adds overlap),
  // flushed into 32 bits before 128 additions of 255 could overflow a signed lane.
  const __m128i low_bytes = _mm_set1_epi16(0x00FF);
  const __m128i ones = _mm_set1_epi16(1);
  __m128i a0 = _mm_setzero_si128();
  __m128i a1 = _mm_setzero_si128();
  __m128i acc = _mm_setzero_si128();
  int pending = 0;
  for (; 2 * k + 32 <= 2 * n - 1; k += 16) {
    a0 = _mm_add_epi16(a0, _mm_and_si128(load(p + 2 * k), low_bytes));
    a1 = _mm_add_epi16(a1, _mm_and_si128(load(p + 2 * k + 16), low_bytes));
    if (++pending == 128) {
      acc = _mm_add_epi32(acc, _mm_add_epi32(_mm_madd_epi16(a0, ones), _mm_madd_epi16(a1, ones)));
      a0 = a1 = _mm_setzero_si128();
      pending = 0;
    }
  }
  for (; 2 * k + 16 <= 2 * n - 1; k += 8) {
    a0 = _mm_add_epi16(a0, _mm_and_si128(load(p + 2 * k), low_bytes));
  }
  acc = _mm_add_epi32(acc, _mm_add_epi32(_mm_madd_epi16(a0, ones), _mm_madd_epi16(a1, ones)));
  sum = static_cast<std::uint64_t>(lanes32(acc));
#endif
  for (; k < n; ++k) {
    sum += p[2 * static_cast<std::ptrdiff_t>(k)];
  }
  return sum;
}

std::uint64_t sum_u16(const std::uint8_t* p, int n) {
  std::uint64_t sum = 0;
  int k = 0;
#if defined(__SSE2__)
  // madd adds signed words: bias each word by -32768 (flip its top bit), add the bias back at the end.
  const __m128i flip = _mm_set1_epi16(static_cast<short>(0x8000));
  const __m128i ones = _mm_set1_epi16(1);
  __m128i a0 = _mm_setzero_si128();
  __m128i a1 = _mm_setzero_si128();
  std::int64_t blocks = 0;
  for (; k + 16 <= n; k += 16, blocks += 2) {
    a0 = _mm_add_epi32(a0, _mm_madd_epi16(_mm_xor_si128(load(p + 2 * k), flip), ones));
    a1 = _mm_add_epi32(a1, _mm_madd_epi16(_mm_xor_si128(load(p + 2 * k + 16), flip), ones));
  }
  for (; k + 8 <= n; k += 8, ++blocks) {
    a0 = _mm_add_epi32(a0, _mm_madd_epi16(_mm_xor_si128(load(p + 2 * k), flip), ones));
  }
  sum = static_cast<std::uint64_t>(lanes32(_mm_add_epi32(a0, a1)) + blocks * 8 * 32768);
#endif
  for (; k < n; ++k) {
    const std::uint8_t* w = p + 2 * static_cast<std::ptrdiff_t>(k);
    sum += static_cast<unsigned>(w[0]) | (static_cast<unsigned>(w[1]) << 8);
  }
  return sum;
}

std::uint64_t sum_u16_every_other(const std::uint8_t* p, int n) {
  std::uint64_t sum = 0;
  int k = 0;
#if defined(__SSE2__)
  // Sample k is the word at byte 4k; a 16-byte load there holds samples k..k+3 in the low halves
  // of its 32-bit lanes and must end by the last sample's second byte, 4(n-1)+1.
  const __m128i low_words = _mm_set1_epi32(0xFFFF);
  __m128i a0 = _mm_setzero_si128();
  __m128i a1 = _mm_setzero_si128();
  for (; 4 * k + 32 <= 4 * n - 2; k += 8) {
    a0 = _mm_add_epi32(a0, _mm_and_si128(load(p + 4 * k), low_words));
    a1 = _mm_add_epi32(a1, _mm_and_si128(load(p + 4 * k + 16), low_words));
  }
  for (; 4 * k + 16 <= 4 * n - 2; k += 4) {
    a0 = _mm_add_epi32(a0, _mm_and_si128(load(p + 4 * k), low_words));
  }
  sum = lanes32u(a0) + lanes32u(a1);
#endif
  for (; k < n; ++k) {
    const std::uint8_t* w = p + 4 * static_cast<std::ptrdiff_t>(k);
    sum += static_cast<unsigned>(w[0]) | (static_cast<unsigned>(w[1]) << 8);
  }
  return sum;
}

std::uint64_t sum_raw10_every_other(const std::uint8_t* row, int first, int n) {
  std::uint64_t sum = 0;
  int k = 0;
  // Up to the first group that starts with a sample, one pixel at a time.
  for (; k < n && (first + 2 * k) % 4 > 1; ++k) {
    sum += raw10_pixel(row, first + 2 * k);
  }
#if defined(__SSE2__)
  // Then 16 groups (80 bytes, 32 samples) per step. In every group the samples are pixels ph and
  // ph + 2 (ph = the samples' column parity): their high bytes at offsets ph and ph + 2, their low
  // bits in byte 4 at bit 2ph and bit 2ph + 4. Masks pick each part; PSADBW adds bytes, so the low
  // fields come out scaled by their bit position and are divided back exactly.
  const int ph = first % 2;
  const int q0 = first + 2 * k;  // a group's first sample
  const std::uint8_t* base = row + static_cast<std::ptrdiff_t>(q0 / 4) * 5;
  const int groups_left = (n - k) / 2;  // whole groups whose two samples are both wanted
  if (groups_left >= 16) {
    alignas(16) std::array<std::array<std::uint8_t, 16>, 5> hi{};
    alignas(16) std::array<std::array<std::uint8_t, 16>, 5> lo_a{};
    alignas(16) std::array<std::array<std::uint8_t, 16>, 5> lo_b{};
    for (int j = 0; j < 16; ++j) {
      const int g = 5 * j;
      hi[static_cast<std::size_t>((g + ph) / 16)][static_cast<std::size_t>((g + ph) % 16)] = 0xFF;
      hi[static_cast<std::size_t>((g + ph + 2) / 16)][static_cast<std::size_t>((g + ph + 2) % 16)] = 0xFF;
      lo_a[static_cast<std::size_t>((g + 4) / 16)][static_cast<std::size_t>((g + 4) % 16)] =
          static_cast<std::uint8_t>(3U << (2 * ph));
      lo_b[static_cast<std::size_t>((g + 4) / 16)][static_cast<std::size_t>((g + 4) % 16)] =
          static_cast<std::uint8_t>(3U << (2 * ph + 4));
    }
    const __m128i zero = _mm_setzero_si128();
    __m128i acc_hi = zero;
    __m128i acc_a = zero;
    __m128i acc_b = zero;
    int blocks = 0;
    for (; blocks + 1 <= groups_left / 16; ++blocks) {
      const std::uint8_t* b = base + static_cast<std::ptrdiff_t>(blocks) * 80;
      for (std::size_t m = 0; m < 5; ++m) {
        const __m128i v = load(b + 16 * m);
        acc_hi = _mm_add_epi64(acc_hi, _mm_sad_epu8(_mm_and_si128(v, load(hi[m].data())), zero));
        acc_a = _mm_add_epi64(acc_a, _mm_sad_epu8(_mm_and_si128(v, load(lo_a[m].data())), zero));
        acc_b = _mm_add_epi64(acc_b, _mm_sad_epu8(_mm_and_si128(v, load(lo_b[m].data())), zero));
      }
    }
    sum += 4 * lanes64(acc_hi) + (lanes64(acc_a) >> (2 * ph)) + (lanes64(acc_b) >> (2 * ph + 4));
    k += blocks * 32;
  }
#endif
  for (; k < n; ++k) {
    sum += raw10_pixel(row, first + 2 * k);
  }
  return sum;
}

}  // namespace timerig::drivers::camera
