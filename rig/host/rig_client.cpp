#include "rig/host/rig_client.hpp"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace timerig::rig::host {

using protocol::Frame;
using protocol::MsgType;

namespace {
constexpr Duration kDefaultCommandDeadline = milliseconds(500);
constexpr Duration kFirstRetryInterval = milliseconds(50);
constexpr Duration kMinRetryInterval = milliseconds(20);
constexpr Duration kMaxRetryInterval = milliseconds(200);
constexpr std::size_t kRoundTripWindow = 16;
}  // namespace

RigClient::RigClient(Link& link, Runtime& runtime) : link_(link), runtime_(runtime) {
  link_.on_receive([this](HostTime arrival, std::span<const std::uint8_t> bytes) { receive(arrival, bytes); });
  if (auto* real = dynamic_cast<RealRuntime*>(&runtime_)) {
    pump_ = real->add_pump([this](Duration /*max_wait*/) { resend_due(); });
  }
}

RigClient::~RigClient() {
  pump_.reset();
  *alive_ = false;
  link_.on_receive({});
}

std::uint16_t RigClient::next_seq() {
  // kUnknownSeq is what the rig's errors about unreadable frames carry: never a request's own.
  if (tx_seq_ == protocol::kUnknownSeq) {
    tx_seq_ = 0;
  }
  return tx_seq_++;
}

template <class Msg>
std::uint16_t RigClient::send(const Msg& msg) {
  std::uint8_t wire[protocol::kMaxWireFrame];
  const std::uint16_t seq = next_seq();
  const std::size_t n = protocol::encode_message(msg, seq, wire, sizeof wire);
  link_.write(std::span<const std::uint8_t>(wire, n));
  return seq;
}

template <class Msg>
std::uint16_t RigClient::send_command(const Msg& msg, HostTime deadline) {
  PendingCommand command;
  command.wire.resize(protocol::kMaxWireFrame);
  const std::uint16_t seq = next_seq();
  command.wire.resize(protocol::encode_message(msg, seq, command.wire.data(), command.wire.size()));
  command.type = Msg::kType;
  command.first_sent = runtime_.now();
  command.next_send = command.first_sent + retry_interval();
  command.deadline = deadline;
  link_.write(command.wire);
  check_retries_at(std::min(command.next_send, command.deadline));
  pending_[seq] = std::move(command);
  return seq;
}

Duration RigClient::retry_interval() const {
  if (round_trips_.empty()) {
    return kFirstRetryInterval;
  }
  const Duration longest = *std::max_element(round_trips_.begin(), round_trips_.end());
  return std::clamp(longest * 2, kMinRetryInterval, kMaxRetryInterval);
}

void RigClient::note_round_trip(Duration rtt) {
  round_trips_.push_back(rtt);
  if (round_trips_.size() > kRoundTripWindow) {
    round_trips_.pop_front();
  }
}

void RigClient::check_retries_at(HostTime when) {
  auto* world = runtime_.world();
  if (world == nullptr) {
    return;  // a real runtime runs resend_due() from its pump
  }
  world->scheduler().schedule_at(sim::to_sim(when), [this, alive = std::weak_ptr<bool>(alive_)] {
    if (!alive.expired()) {
      resend_due();
    }
  });
}

void RigClient::resend_due() {
  if (!link_.is_open()) {
    return;
  }
  const HostTime now = runtime_.now();
  for (auto it = pending_.begin(); it != pending_.end();) {
    const std::uint16_t seq = it->first;
    PendingCommand& c = it->second;
    // The rig remembers only the last kCommandWindow sequence numbers: a repeat from further back
    // could run twice.
    const bool beyond_window = static_cast<std::uint16_t>(tx_seq_ - seq) >= protocol::kCommandWindow;
    if (!(now < c.deadline) || beyond_window) {
      ++stats_.commands_expired;
      spdlog::debug("{}: {} seq {} got no answer in {} sends", link_.name(), protocol::msg_type_name(c.type), seq,
                    c.sends);
      if (awaited_.count(seq) != 0) {
        expired_[seq] = c.sends;
      }
      it = pending_.erase(it);
      continue;
    }
    if (!(now < c.next_send)) {
      link_.write(c.wire);
      ++c.sends;
      ++stats_.commands_resent;
      c.next_send = now + retry_interval();
      check_retries_at(std::min(c.next_send, c.deadline));
    }
    ++it;
  }
}

void RigClient::answered(std::uint16_t seq, HostTime arrival) {
  const auto it = pending_.find(seq);
  if (it == pending_.end()) {
    return;  // the answer to a repeat, or to a command given up on
  }
  if (it->second.sends == 1) {
    note_round_trip(arrival - it->second.first_sent);  // only unambiguous round trips (Karn)
  }
  pending_.erase(it);
  answered_.push_back(seq);
  if (answered_.size() > protocol::kCommandWindow) {
    answered_.pop_front();
  }
}

void RigClient::await_answer(std::uint16_t seq, const std::string& what) {
  awaited_.insert(seq);
  const auto it = pending_.find(seq);
  const Duration until_deadline = it == pending_.end() ? Duration{0} : it->second.deadline - runtime_.now();
  wait([this, seq] { return pending_.count(seq) == 0; }, until_deadline + milliseconds(1));
  awaited_.erase(seq);
  const auto expired = expired_.find(seq);
  if (expired != expired_.end() || pending_.count(seq) != 0) {
    const int sends = expired != expired_.end() ? expired->second : pending_.at(seq).sends;
    expired_.erase(seq);
    pending_.erase(seq);
    throw DeviceError(fmt::format("{}: no answer to {} ({} sends in {} ms)", link_.name(), what, sends,
                                  to_milliseconds(until_deadline)),
                      !link_.is_open());
  }
  for (const auto& e : errors_) {
    if (e.request_seq == seq) {
      throw DeviceError(fmt::format("{}: rig refused {}: {}", link_.name(), what,
                                    protocol::error_code_name(static_cast<protocol::ErrorCode>(e.code))));
    }
  }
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
    hello_sent_ = runtime_.now();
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

std::uint32_t RigClient::schedule_pulse(std::uint8_t channel, RigTime at, Duration width, protocol::Polarity polarity,
                                        std::optional<HostTime> deadline) {
  protocol::SchedulePulse request{};
  request.pulse_id = next_pulse_id_++;
  request.at_ticks = rig_to_ticks(at);
  request.width_ticks = static_cast<std::uint32_t>(std::max<std::uint64_t>(1, rig_to_ticks(RigTime{} + width)));
  request.channel = channel;
  request.polarity = static_cast<std::uint8_t>(polarity);
  send_command(request, deadline.value_or(runtime_.now() + kDefaultCommandDeadline));
  return request.pulse_id;
}

void RigClient::configure_input(std::uint8_t channel, std::uint8_t edges, Duration timeout) {
  configured_inputs_[channel] = edges;
  const std::uint16_t seq = send_command(protocol::ConfigureInput{channel, edges}, runtime_.now() + timeout);
  await_answer(seq, fmt::format("configure input {}", channel));
}

std::optional<protocol::Status> RigClient::status(Duration timeout) {
  // A status request changes nothing on the rig, so a retry is just another request.
  const std::uint64_t before = status_replies_;
  const HostTime deadline = runtime_.now() + timeout;
  while (runtime_.now() < deadline) {
    const HostTime sent = runtime_.now();
    send(protocol::StatusRequest{});
    const Duration wait_for = std::min(retry_interval(), deadline - sent);
    if (wait([this, before] { return status_replies_ != before; }, wait_for)) {
      return last_status_;
    }
    if (!link_.is_open() || runtime_.stop_requested()) {
      break;
    }
  }
  return std::nullopt;
}

void RigClient::set_counter(std::uint64_t ticks, Duration timeout) {
  const std::uint16_t seq = send_command(protocol::SetCounter{ticks}, runtime_.now() + timeout);
  await_answer(seq, "set counter");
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
  // Pulses and counter loads still being retried were meant for the counter that is gone.
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->second.type == MsgType::configure_input) {
      ++it;
      continue;
    }
    if (awaited_.count(it->first) != 0) {
      expired_[it->first] = it->second.sends;
    }
    it = pending_.erase(it);
  }
  // The rig forgot its configuration and its counter restarted: restore the one, report the other.
  for (const auto& [channel, edges] : configured_inputs_) {
    send_command(protocol::ConfigureInput{channel, edges}, runtime_.now() + kDefaultCommandDeadline);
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
      fresh.clock_source = id.clock_source < protocol::kClockSourceCount
                               ? static_cast<protocol::ClockSource>(id.clock_source)
                               : protocol::ClockSource::crystal;
      if (fresh.clock_source == protocol::ClockSource::internal_rc ||
          fresh.clock_source == protocol::ClockSource::internal_rc_no_pll) {
        spdlog::warn(
            "{}: rig {} runs on its internal RC oscillator ({}): its crystal did not start, so its clock is "
            "good to about 1 % instead of tens of ppm; check the 8 MHz crystal",
            link_.name(), fresh.serial, protocol::clock_source_name(fresh.clock_source));
      }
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
        note_round_trip(arrival - hello_sent_);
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
      note_round_trip(arrival - x.t1);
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
      answered(static_cast<std::uint16_t>(a.request_seq), arrival);  // a copy: packed members do not bind to references
      break;
    }
    case MsgType::error: {
      protocol::Error e{};
      frame.get(e);
      const auto seq = static_cast<std::uint16_t>(e.request_seq);
      // A repeated command gets its refusal again: kept once.
      if (std::find(answered_.begin(), answered_.end(), seq) == answered_.end() || seq == protocol::kUnknownSeq) {
        ++stats_.errors_from_rig;
        errors_.push_back(e);
      }
      if (seq != protocol::kUnknownSeq) {
        answered(seq, arrival);
      }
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
