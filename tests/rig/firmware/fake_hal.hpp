#pragma once
// A HAL for unit tests of the firmware core: the counter is whatever the test sets, armed pulses
// and transmitted bytes are recorded, and the test plays the hardware's part by calling back into
// the core (fire a pulse, capture an edge).

#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "rig/firmware/core/hal.hpp"
#include "rig/protocol/frame.hpp"

namespace timerig::rig::testing {

class FakeHal final : public firmware::Hal {
 public:
  struct Armed {
    std::uint32_t at;
    std::uint32_t width;
    bool active_low;
  };

  std::uint32_t counter() override { return raw & mask(); }
  void set_counter(std::uint32_t value) override { raw = value; }
  [[nodiscard]] std::uint32_t timer_hz() const override { return 1000000; }
  [[nodiscard]] std::uint8_t counter_bits() const override { return bits; }
  [[nodiscard]] std::uint8_t output_channels() const override { return 2; }
  bool arm_pulse(std::uint8_t channel, std::uint32_t at, std::uint32_t width, bool active_low) override {
    armed[channel] = Armed{at, width, active_low};
    ++arm_calls;
    return true;
  }
  void disarm_pulse(std::uint8_t channel) override { armed.erase(channel); }
  [[nodiscard]] std::uint32_t min_lead_ticks() const override { return 5; }
  [[nodiscard]] std::uint8_t input_channels() const override { return 2; }
  void configure_capture(std::uint8_t channel, std::uint8_t edges) override {
    capture[channel] = edges;
    ++configure_calls;
  }
  void link_write(const std::uint8_t* data, std::size_t length) override { tx.insert(tx.end(), data, data + length); }
  [[nodiscard]] std::uint32_t boot_counter() const override { return boots; }
  void serial(char out[firmware::kSerialLength]) const override {
    std::memset(out, 0, firmware::kSerialLength);
    std::memcpy(out, "FAKE-1", 6);
  }
  [[nodiscard]] protocol::ClockSource clock_source() const override { return clock; }

  [[nodiscard]] std::uint32_t mask() const { return bits >= 32 ? 0xFFFFFFFFU : (1U << bits) - 1U; }

  /// Decodes everything transmitted since the last call.
  std::vector<protocol::Frame> take_frames() {
    std::vector<protocol::Frame> frames;
    for (const auto b : tx) {
      if (decoder.push(b) == protocol::FrameDecoder::Result::frame) {
        frames.push_back(decoder.frame());
      }
    }
    tx.clear();
    return frames;
  }

  std::uint32_t raw = 0;
  std::uint8_t bits = 32;
  std::uint32_t boots = 1;
  std::map<std::uint8_t, Armed> armed;
  std::map<std::uint8_t, std::uint8_t> capture;
  int configure_calls = 0;
  int arm_calls = 0;
  protocol::ClockSource clock = protocol::ClockSource::crystal;
  std::vector<std::uint8_t> tx;
  protocol::FrameDecoder decoder;
};

/// Encodes a host request.
template <class Msg>
std::vector<std::uint8_t> request(const Msg& msg, std::uint16_t seq) {
  std::vector<std::uint8_t> out(protocol::kMaxWireFrame);
  out.resize(protocol::encode_message(msg, seq, out.data(), out.size()));
  return out;
}

}  // namespace timerig::rig::testing
