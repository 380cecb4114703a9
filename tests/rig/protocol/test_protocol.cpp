// The wire protocol: round trips of every message, and rejection of corrupt, truncated, oversized
// and foreign frames by the stream decoder.

#include <catch2/catch.hpp>
#include <cstring>
#include <random>
#include <vector>

#include "rig/protocol/protocol.hpp"

using namespace timerig::rig::protocol;

namespace {

std::vector<std::uint8_t> encode(const auto& msg, std::uint16_t seq) {
  std::vector<std::uint8_t> out(kMaxWireFrame);
  const std::size_t n = encode_message(msg, seq, out.data(), out.size());
  REQUIRE(n > 0);
  out.resize(n);
  return out;
}

struct Decoded {
  std::vector<Frame> frames;
  std::vector<ErrorCode> errors;
};

Decoded feed(const std::vector<std::uint8_t>& bytes) {
  FrameDecoder decoder;
  Decoded d;
  for (const auto b : bytes) {
    switch (decoder.push(b)) {
      case FrameDecoder::Result::frame:
        d.frames.push_back(decoder.frame());
        break;
      case FrameDecoder::Result::error:
        d.errors.push_back(decoder.error());
        break;
      case FrameDecoder::Result::pending:
        break;
    }
  }
  return d;
}

std::vector<std::uint8_t> raw_cobs(const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> out(cobs_max_encoded_size(raw.size()) + 1);
  const std::size_t n = cobs_encode(raw.data(), raw.size(), out.data(), out.size());
  out.resize(n);
  out.push_back(0);
  return out;
}

}  // namespace

TEST_CASE("COBS round-trips arbitrary data, including zero runs and 254-byte blocks") {
  std::mt19937 rng(7);
  for (const std::size_t length : {0UL, 1UL, 2UL, 253UL, 254UL, 255UL, 600UL}) {
    for (int zero_every : {0, 1, 3, 500}) {
      std::vector<std::uint8_t> in(length);
      for (std::size_t i = 0; i < length; ++i) {
        in[i] = (zero_every > 0 && i % static_cast<std::size_t>(zero_every) == 0)
                    ? 0
                    : static_cast<std::uint8_t>(1 + rng() % 255);
      }
      std::vector<std::uint8_t> enc(cobs_max_encoded_size(length));
      const std::size_t n = cobs_encode(in.data(), in.size(), enc.data(), enc.size());
      REQUIRE(n > 0);
      for (std::size_t i = 0; i < n; ++i) {
        REQUIRE(enc[i] != 0);
      }
      std::vector<std::uint8_t> dec(length + 1);
      const long m = cobs_decode(enc.data(), n, dec.data(), dec.size());
      REQUIRE(m == static_cast<long>(length));
      dec.resize(length);
      REQUIRE(dec == in);
    }
  }
}

TEST_CASE("CRC-32 matches the IEEE check value and detects a flipped bit") {
  const std::uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  REQUIRE(crc32(digits, 9) == 0xCBF43926U);
  REQUIRE(crc32_update(crc32(digits, 4), digits + 4, 5) == 0xCBF43926U);
  std::uint8_t copy[9];
  std::memcpy(copy, digits, 9);
  copy[3] ^= 0x10;
  REQUIRE(crc32(copy, 9) != 0xCBF43926U);
}

TEST_CASE("every message round-trips through a frame with its fields and sequence number") {
  Identify id{};
  std::memcpy(id.serial, "RIG-0042", 8);
  id.nonce = 0xA5A5A5A5U;
  id.timer_hz = 1000000;
  id.boot_counter = 17;
  id.fw_major = 1;
  id.fw_minor = 2;
  id.fw_patch = 3;
  id.counter_bits = 32;
  id.output_channels = 4;
  id.input_channels = 2;
  id.edge_log_capacity = 256;
  id.now_ticks = 0x1234567890ULL;
  const auto bytes = encode(id, 0xFFFE);
  REQUIRE(bytes.size() <= kMaxWireFrame);
  const auto d = feed(bytes);
  REQUIRE(d.errors.empty());
  REQUIRE(d.frames.size() == 1);
  REQUIRE(d.frames[0].seq == 0xFFFE);
  REQUIRE(d.frames[0].version == kProtocolVersion);
  Identify back{};
  REQUIRE(d.frames[0].get(back));
  REQUIRE(std::memcmp(&back, &id, sizeof id) == 0);
  TimesyncResponse wrong{};
  REQUIRE_FALSE(d.frames[0].get(wrong));

  TimesyncResponse ts{-123456789012345LL, 0xFFFFFFFFULL + 5, 0xFFFFFFFFULL + 9, 3};
  SchedulePulse sp{99, 1ULL << 33U, 500, 1, static_cast<std::uint8_t>(Polarity::active_low)};
  PulseFired pf{99, (1ULL << 33U) + 1, 501, 1, kPulseLate};
  EdgeEvent ee{0xABCDEF, 12, 65535, 1, static_cast<std::uint8_t>(Edge::falling)};
  Status st{1, 2, 3, 4, 5, 6, 7};
  Error er{kUnknownSeq, 0, static_cast<std::uint8_t>(ErrorCode::bad_crc), 42};
  std::vector<std::uint8_t> stream;
  for (const auto& chunk :
       {encode(ts, 1), encode(sp, 2), encode(pf, 3), encode(ee, 4), encode(st, 5), encode(er, 6),
        encode(StatusRequest{}, 7), encode(Hello{5}, 8), encode(SetCounter{9}, 9),
        encode(ConfigureInput{1, kEdgesBoth}, 10), encode(Ack{10, 4, 0}, 11), encode(TimesyncRequest{77}, 12)}) {
    stream.insert(stream.end(), chunk.begin(), chunk.end());
    stream.push_back(0);  // an empty frame between: ignored
  }
  const auto all = feed(stream);
  REQUIRE(all.errors.empty());
  REQUIRE(all.frames.size() == 12);
  for (std::size_t i = 0; i < all.frames.size(); ++i) {
    REQUIRE(all.frames[i].seq == i + 1);
  }
  TimesyncResponse ts2{};
  REQUIRE(all.frames[0].get(ts2));
  REQUIRE(+ts2.t1_ns == +ts.t1_ns);
  REQUIRE(+ts2.t3_ticks == +ts.t3_ticks);
  SchedulePulse sp2{};
  REQUIRE(all.frames[1].get(sp2));
  REQUIRE(+sp2.at_ticks == +sp.at_ticks);
  REQUIRE(+sp2.polarity == +sp.polarity);
  EdgeEvent ee2{};
  REQUIRE(all.frames[3].get(ee2));
  REQUIRE(+ee2.edge_seq == 65535);
  StatusRequest sr{};
  REQUIRE(all.frames[6].get(sr));
  REQUIRE(all.frames[6].payload_length == 0);
}

TEST_CASE("a corrupted byte anywhere in a frame is rejected, and the next frame still decodes") {
  const auto good = encode(TimesyncResponse{1, 2, 3, 4}, 9);
  for (std::size_t i = 0; i + 1 < good.size(); ++i) {
    for (const std::uint8_t flip : {0x01, 0x80, 0xFF}) {
      auto bad = good;
      bad[i] ^= flip;
      auto stream = bad;
      stream.insert(stream.end(), good.begin(), good.end());
      const auto d = feed(stream);
      // The corrupted frame never passes as a frame of its own; the good one always survives.
      REQUIRE(d.frames.size() == 1);
      REQUIRE(!d.errors.empty());
      TimesyncResponse r{};
      REQUIRE(d.frames.back().get(r));
      REQUIRE(+r.t3_ticks == 3);
    }
  }
}

TEST_CASE("truncated, oversized, foreign-version, unknown-type and wrong-length frames are rejected by name") {
  const auto good = encode(TimesyncRequest{5}, 1);
  SECTION("truncated: a frame cut short loses its CRC") {
    std::vector<std::uint8_t> cut(good.begin(), good.begin() + 5);
    cut.push_back(0);
    const auto d = feed(cut);
    REQUIRE(d.frames.empty());
    REQUIRE(d.errors.size() == 1);
    REQUIRE((d.errors[0] == ErrorCode::bad_crc || d.errors[0] == ErrorCode::bad_cobs));
    const auto tiny = feed(raw_cobs({1, 2, 3}));
    REQUIRE(tiny.errors == std::vector<ErrorCode>{ErrorCode::truncated});
  }
  SECTION("oversized: bytes past the largest frame before a delimiter") {
    std::vector<std::uint8_t> junk(200, 0x55);
    junk.push_back(0);
    junk.insert(junk.end(), good.begin(), good.end());
    const auto d = feed(junk);
    REQUIRE(d.errors == std::vector<ErrorCode>{ErrorCode::oversized});
    REQUIRE(d.frames.size() == 1);
  }
  SECTION("oversized payload cannot be encoded") {
    std::uint8_t payload[kMaxPayload + 1] = {};
    std::uint8_t out[128];
    REQUIRE(encode_raw_frame(0x02, 0, payload, sizeof payload, out, sizeof out) == 0);
  }
  SECTION("another protocol version") {
    std::uint8_t payload[8] = {};
    std::uint8_t out[kMaxWireFrame];
    const auto n = encode_raw_frame(0x02, 3, payload, 8, out, sizeof out, kProtocolVersion + 1);
    const auto d = feed(std::vector<std::uint8_t>(out, out + n));
    REQUIRE(d.errors == std::vector<ErrorCode>{ErrorCode::bad_version});
  }
  SECTION("unknown type and wrong length name the request's seq") {
    std::uint8_t payload[8] = {};
    std::uint8_t out[kMaxWireFrame];
    auto n = encode_raw_frame(0x42, 3, payload, 8, out, sizeof out);
    FrameDecoder dec;
    FrameDecoder::Result r = FrameDecoder::Result::pending;
    for (std::size_t i = 0; i < n; ++i) {
      r = dec.push(out[i]);
    }
    REQUIRE(r == FrameDecoder::Result::error);
    REQUIRE(dec.error() == ErrorCode::unknown_type);
    REQUIRE(dec.frame().seq == 3);
    n = encode_raw_frame(0x02, 4, payload, 7, out, sizeof out);
    for (std::size_t i = 0; i < n; ++i) {
      r = dec.push(out[i]);
    }
    REQUIRE(dec.error() == ErrorCode::bad_length);
    REQUIRE(dec.frame().seq == 4);
  }
}
