#include "rig/sim/sim_rig.hpp"

#include <cmath>
#include <cstring>
#include <random>

#include <fmt/format.h>

#include "core/sim/wiring.hpp"
#include "rig/protocol/messages.hpp"

namespace timerig::rig::sim_port {

namespace {
constexpr double kTwo32 = 4294967296.0;
constexpr Duration kKeepalive = seconds(10);  // main-loop poll with nothing else to do
constexpr Duration kMainLoopLatency = microseconds(20);
}  // namespace

SimRig::SimRig(sim::SimWorld& world, SimRigParams params)
    : world_(world),
      params_(std::move(params)),
      oscillator_(params_.oscillator, world.rng("rig.oscillator")),
      link_rng_(world.rng("rig.link")) {
  if (params_.link.rx_latency_timer_ms > 0.0) {
    // The bridge's timer runs on its own, at a phase nothing else knows.
    rx_timer_phase_ = from_seconds(world.rng("rig.link.bridge").uniform(0.0, params_.link.rx_latency_timer_ms * 1e-3));
  }
  for (std::uint8_t ch = 0; ch < kInputs; ++ch) {
    world_.line(sim::rig_input_line(ch)).subscribe([this, ch](SimTime when, double level) {
      on_input_level(ch, when, level);
    });
  }
  world_.scheduler().schedule_at(SimTime::from_epoch(from_seconds(params_.boot_at_s)), [this] { boot(); });
  for (const double at : params_.reset_at_s) {
    world_.scheduler().schedule_at(SimTime::from_epoch(from_seconds(at)), [this] { reset(); });
  }
  if (params_.unplug_at_s) {
    world_.scheduler().schedule_at(SimTime::from_epoch(from_seconds(*params_.unplug_at_s)), [this] {
      if (host_end_ != nullptr) {
        host_end_->unplug(*params_.unplug_at_s);
      }
    });
  }
}

SimRig::~SimRig() {
  if (host_end_ != nullptr) {
    host_end_->rig_ = nullptr;
  }
  ++generation_;
}

std::unique_ptr<host::Link> SimRig::make_link() {
  auto link = std::make_unique<SimLink>(*this);
  if (host_end_ != nullptr) {
    host_end_->rig_ = nullptr;
  }
  host_end_ = link.get();
  return link;
}

SimLink::~SimLink() {
  if (rig_ != nullptr && rig_->host_end_ == this) {
    rig_->host_end_ = nullptr;
  }
}

void SimLink::do_write(std::span<const std::uint8_t> bytes) {
  if (rig_ != nullptr) {
    rig_->host_write(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
  }
}

void SimLink::unplug(double at_s) { mark_lost(fmt::format("the rig was unplugged at {:g} s (simulated)", at_s)); }

void SimLink::do_close() {
  if (rig_ != nullptr && rig_->host_end_ == this) {
    rig_->host_end_ = nullptr;
  }
  rig_ = nullptr;
}

// --- life cycle -------------------------------------------------------------------------------

void SimRig::boot() {
  ++generation_;
  ++boots_;
  // The first boot shows the oscillator's own reading (rig time = offset_s + (1 + drift) * host
  // time); after a reset the hardware counter starts again from zero.
  boot_local_ns_ = boots_ == 1 ? 0 : oscillator_.local_ns(world_.now());
  count_adjust_ = 0;
  poll_pending_ = false;
  for (auto& events : armed_events_) {
    events.clear();
  }
  on_pending_.fill(false);
  core_.emplace(*this, kSimFirmwareVersion);
  core_->boot();
  schedule_keepalive();
}

void SimRig::reset() {
  if (!core_) {
    return;
  }
  for (auto& events : armed_events_) {
    for (const auto id : events) {
      world_.scheduler().cancel(id);
    }
    events.clear();
  }
  on_pending_.fill(false);
  for (std::uint8_t ch = 0; ch < kOutputs; ++ch) {
    auto& line = world_.line(sim::rig_output_line(ch));
    if (line.level_at(world_.now()) != 0.0) {
      line.set(world_.now(), 0.0);
    }
  }
  core_.reset();
  ++generation_;
  world_.scheduler().schedule_after(kResetDowntime, [this] { boot(); });
}

void SimRig::schedule_poll() {
  if (poll_pending_ || !core_) {
    return;
  }
  poll_pending_ = true;
  const auto gen = generation_;
  world_.scheduler().schedule_after(kMainLoopLatency, [this, gen] {
    if (gen != generation_ || !core_) {
      return;
    }
    poll_pending_ = false;
    core_->poll();
  });
}

void SimRig::schedule_keepalive() {
  const auto gen = generation_;
  world_.scheduler().schedule_after(kKeepalive, [this, gen] {
    if (gen != generation_ || !core_) {
      return;
    }
    core_->poll();
    schedule_keepalive();
  });
}

// --- timer ------------------------------------------------------------------------------------

double SimRig::hw_ticks_at(SimTime t) {
  const double local_since_boot = static_cast<double>(oscillator_.local_ns(t) - boot_local_ns_);
  return local_since_boot * (static_cast<double>(params_.timer_hz) * 1e-9) + static_cast<double>(count_adjust_);
}

SimTime SimRig::true_time_of_count(std::int64_t count) {
  const auto local_since_boot =
      static_cast<std::int64_t>(std::ceil(static_cast<double>(count - count_adjust_) * 1e9 / params_.timer_hz));
  return oscillator_.true_time(boot_local_ns_ + local_since_boot);
}

std::uint32_t SimRig::counter() { return static_cast<std::uint32_t>(hw_count_at(world_.now()) & 0xFFFFFFFFLL); }

void SimRig::set_counter(std::uint32_t value) {
  const std::int64_t free_running = hw_count_at(world_.now()) - count_adjust_;
  count_adjust_ = static_cast<std::int64_t>(value) - free_running;
}

double SimRig::mock_truth_offset_ns(HostTime t) {
  if (!core_) {
    return 0.0;
  }
  const SimTime at = sim::to_sim(t);
  const double hw = hw_ticks_at(at);
  // The firmware's extension differs from the simulator's unwrapped count by whole periods
  // (after a set-counter load); its last reading is within half a period of now.
  const double ext_last = static_cast<double>(core_->last_extended_ticks());
  const double periods = std::round((ext_last - std::floor(hw)) / kTwo32);
  const double rig_ticks = hw + periods * kTwo32;
  return rig_ticks * (1e9 / params_.timer_hz) - static_cast<double>(t.ns());
}

double SimRig::mock_truth_rate_ppm(HostTime t) { return oscillator_.rate_at(sim::to_sim(t)) * 1e6; }

// --- outputs ----------------------------------------------------------------------------------

bool SimRig::arm_pulse(std::uint8_t channel, std::uint32_t at_counter, std::uint32_t width_ticks, bool active_low) {
  if (channel >= kOutputs || on_pending_[channel]) {
    return false;
  }
  const SimTime now = world_.now();
  const std::int64_t count_now = hw_count_at(now);
  const auto ahead = static_cast<std::int64_t>((at_counter - static_cast<std::uint32_t>(count_now)) & 0xFFFFFFFFU);
  const std::int64_t on_count = count_now + ahead;
  const SimTime on = std::max(now, true_time_of_count(on_count));
  const SimTime off = std::max(on, true_time_of_count(on_count + width_ticks));
  const double active = active_low ? 0.0 : 1.0;
  const auto gen = generation_;
  auto& line = world_.line(sim::rig_output_line(channel));
  auto& events = armed_events_[channel];
  events.clear();  // an earlier pulse's inactive edge may still be due; it runs on its own
  on_pending_[channel] = true;
  events.push_back(world_.scheduler().schedule_at(on, [this, gen, &line, active, channel, at_counter, width_ticks] {
    if (gen != generation_ || !core_) {
      return;
    }
    on_pending_[channel] = false;
    line.set(world_.now(), active);
    core_->on_pulse_fired(channel, at_counter, width_ticks);
    schedule_poll();
  }));
  events.push_back(world_.scheduler().schedule_at(off, [this, gen, &line, active] {
    if (gen != generation_) {
      return;
    }
    line.set(world_.now(), 1.0 - active);
  }));
  return true;
}

void SimRig::disarm_pulse(std::uint8_t channel) {
  if (channel >= kOutputs) {
    return;
  }
  for (const auto id : armed_events_[channel]) {
    world_.scheduler().cancel(id);
  }
  armed_events_[channel].clear();
  on_pending_[channel] = false;
}

// --- inputs -----------------------------------------------------------------------------------

void SimRig::configure_capture(std::uint8_t /*channel*/, std::uint8_t /*edges*/) {
  // The simulated capture unit sees every edge; the core keeps only the enabled ones.
}

void SimRig::on_input_level(std::uint8_t channel, SimTime when, double level) {
  const double previous = input_level_[channel];
  input_level_[channel] = level;
  if (!core_ || level == previous) {
    return;
  }
  const auto edge = static_cast<std::uint8_t>(level > previous ? protocol::Edge::rising : protocol::Edge::falling);
  core_->on_capture(channel, edge, static_cast<std::uint32_t>(hw_count_at(when) & 0xFFFFFFFFLL));
  schedule_poll();
}

// --- link -------------------------------------------------------------------------------------

std::optional<SimTime> SimRig::transit(Direction d, std::vector<std::uint8_t>& bytes) {
  const SimLinkParams& p = params_.link;
  if (link_rng_.bernoulli(p.loss_prob)) {
    return std::nullopt;
  }
  if (!bytes.empty() && link_rng_.bernoulli(p.corrupt_prob)) {
    const auto at = static_cast<std::size_t>(link_rng_.next_u64() % bytes.size());
    bytes[at] ^= static_cast<std::uint8_t>(1U << (link_rng_.next_u64() % 8U));
  }
  double delay_us = p.latency_us + (d == Direction::host_to_rig ? p.asymmetry_us : 0.0);
  if (p.jitter_us > 0.0) {
    delay_us += std::exponential_distribution<double>(1.0 / p.jitter_us)(link_rng_.engine());
  }
  if (link_rng_.bernoulli(p.spike_prob_at(world_.now().seconds()))) {
    delay_us += link_rng_.uniform(p.spike_min_ms, p.spike_max_ms) * 1000.0;
  }
  // Bytes of one direction never overtake each other.
  auto& last = last_arrival_[d == Direction::host_to_rig ? 0 : 1];
  SimTime arrival = std::max(world_.now() + from_microseconds(delay_us), last);
  if (d == Direction::rig_to_host && p.rx_latency_timer_ms > 0.0) {
    arrival = next_bridge_flush(arrival);
  }
  last = arrival;
  return arrival;
}

SimTime SimRig::next_bridge_flush(SimTime ready) const {
  const Duration period = from_milliseconds(params_.link.rx_latency_timer_ms);
  const Duration since = ready.since_epoch() - rx_timer_phase_;
  const std::int64_t ticks = since.count() <= 0 ? 0 : (since.count() + period.count() - 1) / period.count();
  return SimTime::from_epoch(rx_timer_phase_ + period * ticks);
}

void SimRig::host_write(std::vector<std::uint8_t> bytes) {
  const auto arrival = transit(Direction::host_to_rig, bytes);
  if (!arrival) {
    return;
  }
  world_.scheduler().schedule_at(*arrival, [this, bytes = std::move(bytes)] {
    if (!core_) {
      return;  // powered off or resetting: the bytes fall on deaf ears
    }
    const auto stamp = static_cast<std::uint32_t>(hw_count_at(world_.now()) & 0xFFFFFFFFLL);
    const auto gen = generation_;
    world_.scheduler().schedule_after(kTurnaround, [this, gen, stamp, bytes] {
      if (gen != generation_ || !core_) {
        return;
      }
      core_->on_rx(bytes.data(), bytes.size(), stamp);
      schedule_poll();
    });
  });
}

void SimRig::link_write(const std::uint8_t* data, std::size_t length) {
  std::vector<std::uint8_t> bytes(data, data + length);
  const auto arrival = transit(Direction::rig_to_host, bytes);
  if (!arrival) {
    return;
  }
  world_.scheduler().schedule_at(*arrival, [this, bytes = std::move(bytes)] {
    if (host_end_ != nullptr) {
      host_end_->arrive(sim::to_host(world_.now()), bytes);
    }
  });
}

void SimRig::serial(char out[firmware::kSerialLength]) const {
  std::memset(out, 0, firmware::kSerialLength);
  std::memcpy(out, params_.serial.data(), std::min(params_.serial.size(), firmware::kSerialLength - 1));
}

}  // namespace timerig::rig::sim_port
