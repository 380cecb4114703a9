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

/// The high 8 bits of pixel q of a RAW10 row.
unsigned raw10_high(const std::uint8_t* row, int q) { return row[static_cast<std::ptrdiff_t>(q / 4) * 5 + q % 4]; }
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

std::uint64_t sum_raw10_high_every_other(const std::uint8_t* row, int first, int n, std::size_t row_bytes) {
  if (n <= 0) {
    return 0;
  }
  // In a group of 4 pixels [h0 h1 h2 h3 L], the samples of column parity ph are pixels ph and
  // ph + 2, whose high bytes sit at offsets ph and ph + 2.
  const auto ph = static_cast<std::size_t>(first % 2);
  std::uint64_t sum = 0;
  int k = 0;
  if ((first % 4) > 1) {  // starts on a group's second sample
    sum += raw10_high(row, first);
    ++k;
  }
  std::size_t groups = static_cast<std::size_t>(n - k) / 2;
  const std::uint8_t* base = row + static_cast<std::size_t>(first + 2 * k) / 4 * 5;
#if defined(__SSE2__)
  // 16 groups (80 bytes, 5 vectors) per step under a mask of their wanted high bytes; the last
  // step may hold fewer groups while its 80 bytes still lie in the row.
  struct Masks {
    alignas(16) std::array<std::array<std::array<std::uint8_t, 16>, 5>, 17> by_groups{};  // [groups][vector]
  };
  static const std::array<Masks, 2> masks = [] {
    std::array<Masks, 2> m{};
    for (std::size_t p = 0; p < 2; ++p) {
      for (std::size_t g = 0; g <= 16; ++g) {
        for (std::size_t j = 0; j < g; ++j) {
          for (const std::size_t byte : {5 * j + p, 5 * j + p + 2}) {
            m[p].by_groups[g][byte / 16][byte % 16] = 0xFF;
          }
        }
      }
    }
    return m;
  }();
  const __m128i zero = _mm_setzero_si128();
  __m128i acc = zero;
  while (groups > 0 && base + 80 <= row + row_bytes) {
    const std::size_t g = std::min<std::size_t>(groups, 16);
    const auto& mask = masks[ph].by_groups[g];
    for (std::size_t m = 0; m < 5; ++m) {
      acc = _mm_add_epi64(acc, _mm_sad_epu8(_mm_and_si128(load(base + 16 * m), load(mask[m].data())), zero));
    }
    base += 5 * g;
    groups -= g;
    k += static_cast<int>(2 * g);
  }
  sum += lanes64(acc);
#endif
  for (; groups > 0; --groups, base += 5, k += 2) {
    sum += static_cast<std::uint64_t>(base[ph]) + base[ph + 2];
  }
  if (k < n) {  // ends on a group's first sample
    sum += raw10_high(row, first + 2 * k);
  }
  return sum;
}

}  // namespace timerig::drivers::camera
