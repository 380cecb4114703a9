#include "procedures/pps/sync_truth_check.hpp"

#include <algorithm>
#include <cmath>

#include "procedures/pps/correlated_mean.hpp"

namespace timerig::pps {

TruthCheckResult run_truth_check(const std::vector<EstimateAtEdge>& estimates, const std::vector<drivers::RigEdge>& rig,
                                 HostStampLatency host_latency, Duration window) {
  TruthCheckResult out;
  out.host_latency = host_latency;
  for (const auto& e : estimates) {
    // The edge's instant on the host clock: its stamp less the declared stamping latency.
    const HostTime edge = e.host - host_latency.latency;
    const RigTime predicted = e.model.convert(edge);
    const auto it = std::lower_bound(rig.begin(), rig.end(), predicted,
                                     [](const drivers::RigEdge& r, RigTime t) { return r.source < t; });
    const drivers::RigEdge* best = nullptr;
    for (auto cand = (it == rig.begin() ? it : it - 1); cand != rig.end() && cand <= it; ++cand) {
      const auto gap = cand->source > predicted ? cand->source - predicted : predicted - cand->source;
      if (gap <= window &&
          (!best || gap < (best->source > predicted ? best->source - predicted : predicted - best->source))) {
        best = &*cand;
      }
    }
    if (!best) {
      ++out.unpaired_host;
      continue;
    }
    TruthPair p;
    p.host = e.host;
    p.rig = best->source;
    // The one place two domains meet without a model: both stamps name the same physical edge.
    p.true_offset_ns = static_cast<double>(best->source.ns() - edge.ns());
    p.estimated_offset_ns = static_cast<double>(e.model.offset_at(edge).count());
    p.estimate_sigma_ns = static_cast<double>(e.uncertainty.count());
    if (e.error_bound) {
      p.error_bound_ns = static_cast<double>(e.error_bound->count());
    }
    out.pairs.push_back(p);
  }
  if (out.pairs.empty()) {
    return out;
  }
  std::vector<double> residuals;
  residuals.reserve(out.pairs.size());
  for (const auto& p : out.pairs) {
    residuals.push_back(p.residual_ns());
  }
  const CorrelatedMean m = correlated_mean(residuals);
  out.residual_mean_ns = m.mean;
  out.residual_sd_ns = m.sd;
  out.residual_mean_sigma_ns = m.sigma;
  out.residual_correlation_edges = m.tau;
  out.effective_samples = m.effective_samples;
  out.asymmetry_ns = 2.0 * out.residual_mean_ns;
  // The declared latency moves every truth alike: its uncertainty adds in full, not averaged.
  const double latency_sigma = static_cast<double>(host_latency.sigma.count());
  out.asymmetry_sigma_ns = 2.0 * std::hypot(m.sigma, latency_sigma);
  for (const auto& p : out.pairs) {
    out.corrected_residuals_ns.push_back(p.residual_ns() - out.asymmetry_ns / 2.0);
  }
  return out;
}

}  // namespace timerig::pps
