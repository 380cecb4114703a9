#include "rig/host/rig_client.hpp"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace timerig::rig::host {

using protocol::Frame;
using protocol::MsgType;

RigClient::RigClient(Link& link, Runtime& runtime) : link_(link), runtime_(runtime) {
  link_.on_receive([this](HostTime arrival, std::span<const std::uint8_t> bytes) { receive(arrival, bytes); });
}

RigClient::~RigClient() { link_.on_receive({}); }

template <class Msg>
std::uint16_t RigClient::send(const Msg& msg) {
  std::uint8_t wire[protocol::kMaxWireFrame];
  const std::uint16_t seq = tx_seq_++;
  const std::size_t n = protocol::encode_message(msg, seq, wire, sizeof wire);
  link_.write(std::span<const std::uint8_t>(wire, n));
  return seq;
}

bool RigClient::wait(const std::function<bool()>& done, Duration timeout) {
  const HostTime deadline = runtime_.now() + timeout;
  // Small steps on the simulated clock cost nothing; on real hardware the pump blocks on the link.
  const Duration step = runtime_.simulated() ? microseconds(100) : milliseconds(1);
  while (!done()) {
    const HostTime now = runtime_.now();
    if (!(now < deadline) || runtime_.stop_requested() || !link_.is_open()) {
      return done();
    }
    runtime_.wait_until(std::min(deadline, now + step));
  }
  return true;
}

const RigIdentity& RigClient::hello(Duration timeout, int attempts) {
  for (int attempt = 0; attempt < attempts; ++attempt) {
    identified_ = false;
    hello_nonce_ = static_cast<std::uint32_t>(0x5A000000U + attempt + 1U);
    send(protocol::Hello{hello_nonce_});
    if (wait([this] { return identified_; }, timeout)) {
      return identity_;
    }
  }
  throw DeviceError(fmt::format("{}: the rig did not answer hello ({} attempts of {} ms)", link_.name(), attempts,
                                to_milliseconds(timeout)),
                    !link_.is_open());
}

void RigClient::send_timesync() {
  // T1 is stamped as the last thing before the bytes go to the link.
  protocol::TimesyncRequest request{};
  request.t1_ns = runtime_.now().ns();
  send(request);
}

std::optional<SyncExchange> RigClient::timesync(Duration timeout) {
  last_exchange_.reset();
  const std::uint64_t resets = stats_.resets_seen;
  send_timesync();
  if (!wait([this] { return last_exchange_.has_value(); }, timeout) || stats_.resets_seen != resets) {
    return std::nullopt;
  }
  return last_exchange_;
}

std::uint32_t RigClient::schedule_pulse(std::uint8_t channel, RigTime at, Duration width, protocol::Polarity polarity) {
  protocol::SchedulePulse request{};
  request.pulse_id = next_pulse_id_++;
  request.at_ticks = rig_to_ticks(at);
  request.width_ticks = static_cast<std::uint32_t>(std::max<std::uint64_t>(1, rig_to_ticks(RigTime{} + width)));
  request.channel = channel;
  request.polarity = static_cast<std::uint8_t>(polarity);
  acks_[send(request)] = static_cast<std::uint8_t>(MsgType::schedule_pulse);
  return request.pulse_id;
}

void RigClient::configure_input(std::uint8_t channel, std::uint8_t edges, Duration timeout) {
  configured_inputs_[channel] = edges;
  const std::uint16_t seq = send(protocol::ConfigureInput{channel, edges});
  acks_[seq] = static_cast<std::uint8_t>(MsgType::configure_input);
  if (!wait([this, seq] { return acks_.count(seq) == 0; }, timeout)) {
    throw DeviceError(fmt::format("{}: no answer to configure input {}", link_.name(), channel), !link_.is_open());
  }
  for (const auto& e : errors_) {
    if (e.request_seq == seq) {
      throw DeviceError(fmt::format("{}: rig refused input {}: {}", link_.name(), channel,
                                    protocol::error_code_name(static_cast<protocol::ErrorCode>(e.code))));
    }
  }
}

std::optional<protocol::Status> RigClient::status(Duration timeout) {
  const std::uint64_t before = status_replies_;
  send(protocol::StatusRequest{});
  if (!wait([this, before] { return status_replies_ != before; }, timeout)) {
    return std::nullopt;
  }
  return last_status_;
}

void RigClient::set_counter(std::uint64_t ticks, Duration timeout) {
  const std::uint16_t seq = send(protocol::SetCounter{ticks});
  acks_[seq] = static_cast<std::uint8_t>(MsgType::set_counter);
  if (!wait([this, seq] { return acks_.count(seq) == 0; }, timeout)) {
    throw DeviceError(fmt::format("{}: no answer to set counter", link_.name()), !link_.is_open());
  }
}

std::vector<RigPulseReport> RigClient::take_pulses() {
  std::vector<RigPulseReport> out(pulses_.begin(), pulses_.end());
  pulses_.clear();
  return out;
}

std::vector<RigEdge> RigClient::take_edges() {
  std::vector<RigEdge> out(edges_.begin(), edges_.end());
  edges_.clear();
  return out;
}

std::vector<protocol::Error> RigClient::take_errors() {
  std::vector<protocol::Error> out(errors_.begin(), errors_.end());
  errors_.clear();
  return out;
}

RigTime RigClient::ticks_to_rig(std::uint64_t ticks) const { return RigTime{} + ticks_to_duration(ticks); }

Duration RigClient::ticks_to_duration(std::uint64_t ticks) const {
  const std::uint64_t hz = identity_.timer_hz != 0 ? identity_.timer_hz : 1000000;
  // Split so that 64-bit tick counts do not overflow when scaled to nanoseconds.
  const std::uint64_t whole = ticks / hz;
  const std::uint64_t rest = ticks % hz;
  return Duration{static_cast<std::int64_t>(whole * 1000000000ULL + rest * 1000000000ULL / hz)};
}

std::uint64_t RigClient::rig_to_ticks(RigTime t) const {
  const std::uint64_t hz = identity_.timer_hz != 0 ? identity_.timer_hz : 1000000;
  const auto ns = static_cast<std::uint64_t>(std::max<std::int64_t>(0, t.ns()));
  const std::uint64_t whole = ns / 1000000000ULL;
  const std::uint64_t rest = ns % 1000000000ULL;
  return whole * hz + (rest * hz + 500000000ULL) / 1000000000ULL;
}

void RigClient::receive(HostTime arrival, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes) {
    switch (decoder_.push(b)) {
      case protocol::FrameDecoder::Result::pending:
        break;
      case protocol::FrameDecoder::Result::frame:
        handle(decoder_.frame(), arrival);
        break;
      case protocol::FrameDecoder::Result::error:
        ++stats_.frames_rejected;
        spdlog::debug("{}: rejected frame from rig: {}", link_.name(), protocol::error_code_name(decoder_.error()));
        break;
    }
  }
}

void RigClient::note_boot_counter(std::uint32_t boot_counter) {
  if (!identified_ || boot_counter == identity_.boot_counter) {
    return;
  }
  identity_.boot_counter = boot_counter;
  ++stats_.resets_seen;
  last_edge_seq_.reset();  // the new boot numbers its edges from the start
  spdlog::info("{}: rig reset detected (boot counter {})", link_.name(), boot_counter);
  // The rig forgot its configuration and its counter restarted: restore the one, report the other.
  for (const auto& [channel, edges] : configured_inputs_) {
    acks_[send(protocol::ConfigureInput{channel, edges})] = static_cast<std::uint8_t>(MsgType::configure_input);
  }
  for (const auto& handler : reset_handlers_) {
    handler(identity_);
  }
}

void RigClient::handle(const Frame& frame, HostTime arrival) {
  ++stats_.frames_received;
  if (last_rx_seq_ && frame.seq != static_cast<std::uint16_t>(*last_rx_seq_ + 1) && frame.seq != 0) {
    stats_.rig_frames_missed += static_cast<std::uint16_t>(frame.seq - *last_rx_seq_ - 1);
  }
  last_rx_seq_ = frame.seq;
  switch (frame.type) {
    case MsgType::identify: {
      protocol::Identify id{};
      frame.get(id);
      RigIdentity fresh;
      fresh.serial = std::string(id.serial, strnlen(id.serial, sizeof id.serial));
      fresh.firmware = fmt::format("{}.{}.{}", id.fw_major, id.fw_minor, id.fw_patch);
      fresh.timer_hz = id.timer_hz;
      fresh.counter_bits = id.counter_bits;
      fresh.boot_counter = id.boot_counter;
      fresh.output_channels = id.output_channels;
      fresh.input_channels = id.input_channels;
      fresh.edge_log_capacity = id.edge_log_capacity;
      if (id.nonce == 0) {
        // The announcement of a boot: if we knew the rig already, it has reset.
        if (!identified_) {
          identity_ = fresh;
          identified_ = true;
        } else {
          const std::uint32_t boots = fresh.boot_counter;
          fresh.boot_counter = identity_.boot_counter;
          identity_ = fresh;
          note_boot_counter(boots);
        }
      } else if (id.nonce == hello_nonce_) {
        const bool known = identified_ || identity_.timer_hz != 0;
        const std::uint32_t old_boots = identity_.boot_counter;
        identity_ = fresh;
        identified_ = true;
        if (known && old_boots != fresh.boot_counter) {
          identity_.boot_counter = old_boots;
          note_boot_counter(fresh.boot_counter);
        }
      }
      break;
    }
    case MsgType::timesync_response: {
      protocol::TimesyncResponse r{};
      frame.get(r);
      note_boot_counter(r.boot_counter);
      SyncExchange x{HostTime::from_ns(r.t1_ns), ticks_to_rig(r.t2_ticks), ticks_to_rig(r.t3_ticks), arrival};
      ++stats_.exchanges;
      last_exchange_ = x;
      for (const auto& handler : exchange_handlers_) {
        handler(x);
      }
      break;
    }
    case MsgType::pulse_fired: {
      protocol::PulseFired p{};
      frame.get(p);
      pulses_.push_back(RigPulseReport{p.pulse_id, p.channel, ticks_to_rig(p.fired_ticks),
                                       ticks_to_duration(p.width_ticks), (p.flags & protocol::kPulseLate) != 0,
                                       (p.flags & protocol::kPulseCancelled) != 0, arrival});
      break;
    }
    case MsgType::edge_event: {
      protocol::EdgeEvent e{};
      frame.get(e);
      // The rig numbers every edge it logs: a gap is an edge event lost on the link.
      if (last_edge_seq_ && e.edge_seq != static_cast<std::uint16_t>(*last_edge_seq_ + 1)) {
        stats_.edge_events_missed += static_cast<std::uint16_t>(e.edge_seq - *last_edge_seq_ - 1);
      }
      last_edge_seq_ = e.edge_seq;
      edges_.push_back(RigEdge{e.channel, static_cast<protocol::Edge>(e.edge), ticks_to_rig(e.stamp_ticks), e.dropped,
                               e.edge_seq, arrival, stats_.resets_seen});
      break;
    }
    case MsgType::status: {
      protocol::Status s{};
      frame.get(s);
      note_boot_counter(s.boot_counter);
      last_status_ = s;
      ++status_replies_;
      break;
    }
    case MsgType::ack: {
      protocol::Ack a{};
      frame.get(a);
      acks_.erase(static_cast<std::uint16_t>(a.request_seq));  // a copy: packed members do not bind to references
      break;
    }
    case MsgType::error: {
      protocol::Error e{};
      frame.get(e);
      ++stats_.errors_from_rig;
      errors_.push_back(e);
      acks_.erase(static_cast<std::uint16_t>(e.request_seq));
      spdlog::debug("{}: rig error {} for request seq {}", link_.name(),
                    protocol::error_code_name(static_cast<protocol::ErrorCode>(e.code)),
                    static_cast<unsigned>(e.request_seq));
      break;
    }
    default:
      ++stats_.frames_rejected;
      break;  // a host -> rig message coming back
  }
}

}  // namespace timerig::rig::host
