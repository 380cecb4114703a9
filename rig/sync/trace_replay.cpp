#include "rig/sync/trace_replay.hpp"

#include <cmath>

#include "core/stats/latency_histogram.hpp"
#include "rig/sync/burst_selector.hpp"

namespace timerig::rig {

ReplayResult replay(ClockSyncEstimator& estimator, const ExchangeTrace& trace) {
  ReplayResult r;
  r.points.reserve(trace.points().size());
  BurstSelector bursts(trace.params().burst, trace.params().burst_gap);
  // Where each exchange of the open burst sits in r.points, to mark the one the estimator used.
  std::vector<std::size_t> open;
  const auto feed = [&](const BurstPick& pick) {
    const bool used = estimator.add(pick.fastest);
    for (const std::size_t i : open) {
      const SyncExchange& x = trace.points()[i].exchange;
      if (x.t1 == pick.fastest.t1 && x.t4 == pick.fastest.t4 && i < r.points.size()) {
        r.points[i].used = used;
      }
    }
    open.erase(open.begin(), open.begin() + static_cast<std::ptrdiff_t>(std::min(open.size(), pick.members.size())));
  };
  for (std::size_t i = 0; i < trace.points().size(); ++i) {
    const TracePoint& tp = trace.points()[i];
    ReplayPoint p;
    open.push_back(i);
    r.points.push_back(p);
    for (const BurstPick& pick : bursts.offer(tp.exchange)) {
      feed(pick);
    }
    const SyncEstimate e = estimator.estimate(tp.exchange.t4);
    p.t_s = tp.exchange.t4.seconds();
    if (!e.empty) {
      p.error_ns = static_cast<double>(e.model.offset_at(tp.exchange.t4).count()) - tp.truth_t4_ns;
      p.sigma_ns = static_cast<double>(e.uncertainty.count());
      p.converged = e.converged;
    }
    if (p.converged && !r.first_converged_s) {
      r.first_converged_s = p.t_s;
    }
    p.used = r.points.back().used;
    r.points.back() = p;
  }
  if (const auto last = bursts.flush()) {
    feed(*last);
  }
  return r;
}

double ReplayResult::abs_error_quantile_ns(double p, double from_s) const {
  std::vector<double> errors;
  for (const ReplayPoint& rp : points) {
    if (rp.converged && rp.t_s >= from_s) {
      errors.push_back(std::abs(rp.error_ns));
    }
  }
  return errors.empty() ? NAN : stats::sample_quantile(std::move(errors), p);
}

double ReplayResult::coverage(double k, double from_s) const {
  std::size_t n = 0;
  std::size_t covered = 0;
  for (const ReplayPoint& rp : points) {
    if (rp.converged && rp.t_s >= from_s) {
      ++n;
      covered += std::abs(rp.error_ns) <= k * rp.sigma_ns ? 1 : 0;
    }
  }
  return n == 0 ? NAN : static_cast<double>(covered) / static_cast<double>(n);
}

std::size_t ReplayResult::converged_count(double from_s) const {
  std::size_t n = 0;
  for (const ReplayPoint& rp : points) {
    n += rp.converged && rp.t_s >= from_s ? 1 : 0;
  }
  return n;
}

}  // namespace timerig::rig
