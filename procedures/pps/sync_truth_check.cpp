#include "procedures/pps/sync_truth_check.hpp"

#include <algorithm>
#include <cmath>

namespace timerig::procedures::pps {

TruthCheckResult run_truth_check(const std::vector<EstimateAtEdge>& estimates, const std::vector<drivers::RigEdge>& rig,
                                 Duration window) {
  TruthCheckResult out;
  for (const auto& e : estimates) {
    const RigTime predicted = e.model.convert(e.host);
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
    p.true_offset_ns = static_cast<double>(best->source.ns() - e.host.ns());
    p.estimated_offset_ns = static_cast<double>(e.model.offset_at(e.host).count());
    p.estimate_sigma_ns = static_cast<double>(e.uncertainty.count());
    out.pairs.push_back(p);
  }
  if (out.pairs.empty()) {
    return out;
  }
  const double n = static_cast<double>(out.pairs.size());
  for (const auto& p : out.pairs) {
    out.residual_mean_ns += p.residual_ns() / n;
  }
  double ss = 0;
  for (const auto& p : out.pairs) {
    ss += (p.residual_ns() - out.residual_mean_ns) * (p.residual_ns() - out.residual_mean_ns);
  }
  out.residual_sd_ns = n > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  out.asymmetry_ns = 2.0 * out.residual_mean_ns;
  // Consecutive residuals share most of the estimator's window, so they are far from independent:
  // count one independent sample per window's worth (~60 edges), never fewer than one.
  const double independent = std::max(1.0, n / 60.0);
  out.asymmetry_sigma_ns = 2.0 * out.residual_sd_ns / std::sqrt(independent);
  for (const auto& p : out.pairs) {
    out.corrected_residuals_ns.push_back(p.residual_ns() - out.asymmetry_ns / 2.0);
  }
  return out;
}

}  // namespace timerig::procedures::pps
