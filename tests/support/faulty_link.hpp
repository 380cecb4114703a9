#pragma once
// A rig link that loses what a real one can: bytes dropped at random in either direction (a UART
// overrun, a bridge that drops a USB packet), and whole frames from the rig picked by a filter (an
// acknowledgement lost rather than the command it answers). It wraps any Link; seeded, so a test
// loses the same bytes on every run.

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "rig/host/link.hpp"
#include "rig/protocol/frame.hpp"

namespace timerig::test {

class FaultyLink final : public rig::host::Link {
 public:
  /// Called with each frame the rig sends; true drops the whole frame.
  using FrameFilter = std::function<bool(const rig::protocol::Frame&)>;

  FaultyLink(rig::host::Link& inner, std::uint64_t seed) : inner_(inner), rng_(seed) {
    inner_.on_receive([this](HostTime arrival, std::span<const std::uint8_t> bytes) { from_rig(arrival, bytes); });
    inner_.on_lost([this](const std::string& why) { mark_lost(why); });
  }
  ~FaultyLink() override {
    inner_.on_receive({});
    inner_.on_lost({});
  }
  FaultyLink(const FaultyLink&) = delete;
  FaultyLink& operator=(const FaultyLink&) = delete;

  [[nodiscard]] std::string name() const override { return "faulty:" + inner_.name(); }
  [[nodiscard]] std::size_t max_chunk() const override { return inner_.max_chunk(); }

  double host_to_rig_byte_loss = 0.0;
  double rig_to_host_byte_loss = 0.0;
  FrameFilter drop_from_rig;

  [[nodiscard]] std::uint64_t bytes_dropped() const { return bytes_dropped_; }
  [[nodiscard]] std::uint64_t frames_dropped() const { return frames_dropped_; }

 protected:
  void do_write(std::span<const std::uint8_t> bytes) override {
    std::vector<std::uint8_t> kept;
    for (const std::uint8_t b : bytes) {
      if (lose(host_to_rig_byte_loss)) {
        ++bytes_dropped_;
      } else {
        kept.push_back(b);
      }
    }
    if (!kept.empty()) inner_.write(kept);
  }
  void do_poll(Duration max_wait) override { inner_.poll(max_wait); }
  void do_close() override { inner_.close(); }

 private:
  bool lose(double p) { return p > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }

  void from_rig(HostTime arrival, std::span<const std::uint8_t> bytes) {
    std::vector<std::uint8_t> out;
    for (const std::uint8_t b : bytes) {
      frame_.push_back(b);
      if (b != 0) continue;
      // A whole frame (delimiter included): drop it, or pass its bytes through the byte loss.
      rig::protocol::Frame decoded;
      const bool whole = frame_.size() > 1 && rig::protocol::decode_frame(frame_.data(), frame_.size() - 1, decoded) ==
                                                  rig::protocol::ErrorCode::none;
      if (whole && drop_from_rig && drop_from_rig(decoded)) {
        ++frames_dropped_;
      } else {
        for (const std::uint8_t kept : frame_) {
          if (lose(rig_to_host_byte_loss)) {
            ++bytes_dropped_;
          } else {
            out.push_back(kept);
          }
        }
      }
      frame_.clear();
    }
    if (!out.empty()) deliver(arrival, out);
  }

  rig::host::Link& inner_;
  std::mt19937_64 rng_;
  std::vector<std::uint8_t> frame_;
  std::uint64_t bytes_dropped_ = 0;
  std::uint64_t frames_dropped_ = 0;
};

/// A filter that drops the first acknowledgement of every command, letting its repeats through.
inline FaultyLink::FrameFilter drop_first_ack_of_each_command() {
  auto seen = std::make_shared<std::vector<std::uint16_t>>();
  return [seen](const rig::protocol::Frame& f) {
    rig::protocol::Ack ack{};
    if (!f.get(ack)) return false;
    const auto seq = static_cast<std::uint16_t>(ack.request_seq);
    for (const auto s : *seen) {
      if (s == seq) return false;
    }
    seen->push_back(seq);
    return true;
  };
}

}  // namespace timerig::test
