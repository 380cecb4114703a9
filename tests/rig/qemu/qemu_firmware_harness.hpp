#pragma once
// The real firmware image running in QEMU, spoken to frame by frame over its serial link: what the
// QEMU tests drive. Every received frame is kept with its host arrival stamp.

#include <catch2/catch.hpp>

#include <deque>
#include <optional>
#include <vector>

#include "core/time/clock.hpp"
#include "rig/protocol/protocol.hpp"
#include "rig/qemu/qemu_machine.hpp"

namespace timerig::test {

struct ReceivedFrame {
  HostTime arrival;
  rig::protocol::Frame frame;
};

class QemuFirmware {
 public:
  explicit QemuFirmware(const std::string& firmware = TIMERIG_QEMU_FIRMWARE)
      : machine_(options(firmware), clock_), link_(machine_.take_serial_link()) {
    link_->on_receive([this](HostTime arrival, std::span<const std::uint8_t> bytes) {
      for (const std::uint8_t b : bytes) {
        const auto r = decoder_.push(b);
        if (r == rig::protocol::FrameDecoder::Result::frame) {
          inbox_.push_back({arrival, decoder_.frame()});
        } else if (r == rig::protocol::FrameDecoder::Result::error) {
          ++host_side_rejects_;
        }
      }
    });
    machine_.while_waiting([this] { link_->poll(Duration::zero()); });
  }

  static rig::host::QemuOptions options(const std::string& firmware) {
    rig::host::QemuOptions o;
    o.firmware = firmware;
    return o;
  }

  template <class Msg>
  std::uint16_t send(const Msg& msg) {
    std::uint8_t wire[rig::protocol::kMaxWireFrame];
    const std::uint16_t seq = seq_++;
    const std::size_t n = rig::protocol::encode_message(msg, seq, wire, sizeof wire);
    link_->write(std::span<const std::uint8_t>(wire, n));
    return seq;
  }
  void send_bytes(const std::vector<std::uint8_t>& bytes) { link_->write(bytes); }

  /// Pumps the link for up to `timeout`, returning as soon as a frame of `type` is in the inbox;
  /// removes and returns the first one.
  std::optional<ReceivedFrame> wait_for(rig::protocol::MsgType type, Duration timeout = seconds(3)) {
    const HostTime deadline = clock_.now() + timeout;
    while (true) {
      for (auto it = inbox_.begin(); it != inbox_.end(); ++it) {
        if (it->frame.type == type) {
          ReceivedFrame f = *it;
          inbox_.erase(it);
          return f;
        }
      }
      const HostTime now = clock_.now();
      if (now >= deadline || !link_->is_open()) return std::nullopt;
      link_->poll(std::min<Duration>(deadline - now, milliseconds(20)));
    }
  }

  template <class Msg>
  std::optional<Msg> wait_message(Duration timeout = seconds(3), HostTime* arrival = nullptr) {
    auto f = wait_for(Msg::kType, timeout);
    if (!f) return std::nullopt;
    Msg m{};
    if (!f->frame.get(m)) return std::nullopt;
    if (arrival != nullptr) *arrival = f->arrival;
    return m;
  }

  /// Takes every message of one type that arrives until none has come for `quiet`.
  template <class Msg>
  std::vector<Msg> drain(Duration quiet = milliseconds(300), std::size_t at_most = 100000) {
    std::vector<Msg> out;
    while (out.size() < at_most) {
      auto m = wait_message<Msg>(quiet);
      if (!m) break;
      out.push_back(*m);
    }
    return out;
  }

  /// One status round trip.
  rig::protocol::Status status() {
    send(rig::protocol::StatusRequest{});
    auto s = wait_message<rig::protocol::Status>();
    REQUIRE(s.has_value());
    return *s;
  }

  /// One four-timestamp exchange, T1/T4 on the host clock.
  std::optional<rig::protocol::TimesyncResponse> timesync(HostTime& t1, HostTime& t4) {
    t1 = clock_.now();
    send(rig::protocol::TimesyncRequest{t1.ns()});
    while (true) {
      auto r = wait_message<rig::protocol::TimesyncResponse>(seconds(2), &t4);
      if (!r) return std::nullopt;
      if (r->t1_ns == t1.ns()) return r;  // a late answer to an earlier request is skipped
    }
  }

  rig::host::QemuMachine& machine() { return machine_; }
  const HostClock& clock() const { return clock_; }
  std::deque<ReceivedFrame>& inbox() { return inbox_; }
  [[nodiscard]] int host_side_rejects() const { return host_side_rejects_; }

 private:
  MonotonicHostClock clock_;
  rig::host::QemuMachine machine_;
  std::unique_ptr<rig::host::StreamSocketLink> link_;
  rig::protocol::FrameDecoder decoder_;
  std::deque<ReceivedFrame> inbox_;
  std::uint16_t seq_ = 0;
  int host_side_rejects_ = 0;
};

}  // namespace timerig::test
