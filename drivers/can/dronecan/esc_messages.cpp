#include "drivers/can/dronecan/esc_messages.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/can/dronecan/bit_stream.hpp"

namespace timerig::can::dronecan {

namespace {
constexpr unsigned kCmdBits = 14;
constexpr std::size_t kStatusBits = 110;
}  // namespace

std::vector<std::uint8_t> encode(const RawCommand& m) {
  BitWriter w;
  const std::size_t n = std::min(m.cmd.size(), kRawCommandMaxLength);
  for (std::size_t i = 0; i < n; ++i) {
    const int v = std::clamp<int>(m.cmd[i], -8192, kRawCommandMax);
    w.write_signed(v, kCmdBits);
  }
  return w.bytes();
}

std::vector<std::uint8_t> encode(const EscStatus& m) {
  BitWriter w;
  w.write_unsigned(m.error_count, 32);
  w.write_float16(m.voltage);
  w.write_float16(m.current);
  w.write_float16(m.temperature_k);
  w.write_signed(std::clamp<std::int32_t>(m.rpm, -131072, 131071), 18);
  w.write_unsigned(std::min<unsigned>(m.power_rating_pct, 127U), 7);
  w.write_unsigned(std::min<unsigned>(m.esc_index, 31U), 5);
  return w.bytes();
}

std::optional<RawCommand> decode_raw_command(std::span<const std::uint8_t> payload) {
  // With the tail array optimisation the element count is what fits: padding is under 8 bits.
  const std::size_t n = payload.size() * 8 / kCmdBits;
  if (n > kRawCommandMaxLength) {
    return std::nullopt;
  }
  BitReader r(payload);
  RawCommand m;
  m.cmd.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t v = 0;
    r.read_signed(kCmdBits, v);
    m.cmd.push_back(static_cast<std::int16_t>(v));
  }
  return m;
}

std::optional<EscStatus> decode_esc_status(std::span<const std::uint8_t> payload) {
  if (payload.size() != (kStatusBits + 7) / 8) {
    return std::nullopt;
  }
  BitReader r(payload);
  EscStatus m;
  std::uint64_t u = 0;
  std::int64_t s = 0;
  r.read_unsigned(32, u);
  m.error_count = static_cast<std::uint32_t>(u);
  r.read_float16(m.voltage);
  r.read_float16(m.current);
  r.read_float16(m.temperature_k);
  r.read_signed(18, s);
  m.rpm = static_cast<std::int32_t>(s);
  r.read_unsigned(7, u);
  m.power_rating_pct = static_cast<std::uint8_t>(u);
  r.read_unsigned(5, u);
  m.esc_index = static_cast<std::uint8_t>(u);
  return m;
}

std::int16_t throttle_to_raw(double throttle) {
  const double t = std::clamp(std::isfinite(throttle) ? throttle : 0.0, -1.0, 1.0);
  return static_cast<std::int16_t>(std::lround(t * kRawCommandMax));
}

double raw_to_throttle(std::int16_t raw) { return std::clamp(static_cast<double>(raw) / kRawCommandMax, -1.0, 1.0); }

}  // namespace timerig::can::dronecan
