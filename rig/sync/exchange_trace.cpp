#include "rig/sync/exchange_trace.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/errors.hpp"

namespace timerig::rig {
namespace {

Duration exponential(sim::Rng& rng, Duration mean) {
  if (mean.count() <= 0) {
    return Duration{0};
  }
  std::exponential_distribution<double> d(1.0 / static_cast<double>(mean.count()));
  return Duration{static_cast<std::int64_t>(std::llround(d(rng.engine())))};
}

double burst_factor(const std::vector<DelayBurst>& bursts, HostTime t) {
  double factor = 1.0;
  for (const auto& b : bursts) {
    const Duration into = t.since_epoch() - b.start;
    if (into >= Duration{0} && into < b.length) {
      factor = std::max(factor, b.factor);
    }
  }
  return factor;
}

}  // namespace

ExchangeTrace::ExchangeTrace(TraceParams params)
    : params_(std::move(params)), clock_(params_.clock, sim::Rng::stream(params_.seed, "trace.clock")) {
  if (params_.rate_hz <= 0) {
    throw BadInput("exchange trace: rate_hz must be > 0");
  }
  std::sort(params_.resets.begin(), params_.resets.end());
  for (const Duration r : params_.resets) {
    reset_base_ns_.push_back(clock_.offset_ns_at(SimTime::from_epoch(r)) + static_cast<double>(r.count()));
  }

  if (params_.burst < 1) {
    throw BadInput("exchange trace: burst must be >= 1");
  }
  sim::Rng rng = sim::Rng::stream(params_.seed, "trace.link");
  const Duration period = from_seconds(1.0 / params_.rate_hz);
  for (HostTime tick = HostTime::from_epoch(params_.start); tick < HostTime::from_epoch(params_.start + params_.length);
       tick += period) {
    for (int b = 0; b < params_.burst; ++b) {
      add_exchange(rng, tick + params_.burst_gap * b);
    }
  }
}

void ExchangeTrace::add_exchange(sim::Rng& rng, HostTime t1) {
  const LinkParams& link = params_.link;
  // Every draw happens for every exchange, so changing one probability does not reshuffle the rest.
  const bool lost = rng.bernoulli(link.loss_prob);
  const bool spiked = rng.bernoulli(link.spike_prob);
  const bool spike_up = rng.bernoulli(0.5);
  const Duration spike = from_seconds(rng.uniform(to_seconds(link.spike_min), to_seconds(link.spike_max)));
  const Duration q_up = exponential(rng, link.jitter);
  const Duration q_down = exponential(rng, link.jitter);
  if (lost) {
    return;
  }
  const double factor = burst_factor(params_.bursts, t1);
  auto scaled = [factor](Duration d) {
    return Duration{static_cast<std::int64_t>(std::llround(static_cast<double>(d.count()) * factor))};
  };
  TracePoint p;
  p.up = scaled(link.latency + q_up) + link.asymmetry + (spiked && spike_up ? spike : Duration{0});
  p.down = scaled(link.latency + q_down) + (spiked && !spike_up ? spike : Duration{0});
  const HostTime arrive = t1 + p.up;
  const HostTime reply = arrive + link.turnaround;
  p.exchange = {t1, RigTime::from_ns(rig_ns(arrive)), RigTime::from_ns(rig_ns(reply)), reply + p.down};
  p.truth_mid_ns = truth_ns(p.exchange.midpoint());
  p.truth_t4_ns = truth_ns(p.exchange.t4);
  p.truth_rate = clock_.rate_at(SimTime::from_epoch(p.exchange.midpoint().since_epoch()));
  points_.push_back(p);
}

double ExchangeTrace::counter_base_ns(HostTime t) const {
  double base = 0;
  for (std::size_t i = 0; i < params_.resets.size(); ++i) {
    if (t.since_epoch() >= params_.resets[i]) {
      base = reset_base_ns_[i];
    }
  }
  return base;
}

double ExchangeTrace::truth_ns(HostTime t) const {
  return clock_.offset_ns_at(SimTime::from_epoch(t.since_epoch())) - counter_base_ns(t);
}

std::int64_t ExchangeTrace::rig_ns(HostTime t) const { return t.ns() + std::llround(truth_ns(t)); }

}  // namespace timerig::rig
