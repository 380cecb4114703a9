#include "rig/sync/min_rtt_regression.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace timerig::rig {

bool MinRttRegression::add(const SyncExchange& exchange) {
  if (exchange.rtt() > rtt_gate_ || exchange.rtt() < Duration{0}) {
    return false;
  }
  exchanges_.push_back(exchange);
  while (exchanges_.size() > window_) {
    exchanges_.pop_front();
  }
  return true;
}

SyncEstimate MinRttRegression::estimate(HostTime at) const {
  SyncEstimate e;
  if (exchanges_.empty()) {
    return e;
  }
  e.empty = false;
  std::vector<const SyncExchange*> fastest;
  for (const auto& x : exchanges_) {
    fastest.push_back(&x);
  }
  std::sort(fastest.begin(), fastest.end(), [](const auto* a, const auto* b) { return a->rtt() < b->rtt(); });
  const auto keep =
      std::max<std::size_t>(std::min<std::size_t>(fastest.size(), 2),
                            static_cast<std::size_t>(std::ceil(keep_fraction_ * static_cast<double>(fastest.size()))));
  fastest.resize(keep);
  // offset sample = T2 - (T1 + half_rtt), at the exchange midpoint; relative to the anchor `at`.
  std::vector<double> x;
  std::vector<double> y;
  const std::int64_t ref_offset = [&] {
    const auto* f = fastest.front();
    return f->t2.ns() - (f->t1 + f->rtt() / 2).ns();
  }();
  for (const auto* s : fastest) {
    const HostTime mid = s->t1 + s->rtt() / 2;
    x.push_back(to_seconds(mid - at));
    y.push_back(static_cast<double>(s->t2.ns() - mid.ns() - ref_offset));
  }
  const double n = static_cast<double>(x.size());
  double mx = 0;
  double my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double sxx = 0;
  double sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  const double slope_ns_per_s = sxx > 0 ? sxy / sxx : 0.0;
  const double offset_at_ns = my - slope_ns_per_s * mx;  // at x = 0, i.e. at `at`
  double ss = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (offset_at_ns + slope_ns_per_s * x[i]);
    ss += r * r;
  }
  const double sigma = x.size() > 2 ? std::sqrt(ss / (n - 2)) : 1e6;
  const double offset_sigma = sigma * std::sqrt(1.0 / n + (sxx > 0 ? mx * mx / sxx : 0.0));
  const double rate = slope_ns_per_s * 1e-9;
  const auto offset = Duration{ref_offset + std::llround(offset_at_ns)};
  e.model = ClockModel<domain::Host, domain::Rig>(at, RigTime::from_epoch(at.since_epoch() + offset), rate,
                                                  Duration{std::llround(offset_sigma)},
                                                  sxx > 0 ? sigma / std::sqrt(sxx) * 1e-9 : 0.0);
  e.uncertainty = Duration{std::llround(offset_sigma)};
  e.samples_used = fastest.size();
  e.converged = fastest.size() >= 8 && offset_sigma < 50e3;
  return e;
}

}  // namespace timerig::rig
