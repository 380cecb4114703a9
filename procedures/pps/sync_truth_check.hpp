#pragma once
// The sync truth check: one PPS edge seen by the rig (rig clock) and by the host (canonical clock) is
// one instant in two clocks, so R - H is the true rig - host offset at that instant. The ping-pong
// estimator's offset at H minus that truth is the estimator's own error. A ping-pong exchange
// assumes equal one-way delays; when host->rig takes `a` longer, its offset is biased by +a/2, so
// the mean residual reveals the link asymmetry: a = 2 * mean residual.

#include <optional>
#include <vector>

#include "core/time/clock_model.hpp"
#include "drivers/edges/edge.hpp"

namespace timerig::procedures::pps {

/// The estimator's view at one host PPS edge (captured when the edge was processed).
struct EstimateAtEdge {
  HostTime host;
  ClockModel<domain::Host, domain::Rig> model;
  Duration uncertainty{0};
};

struct TruthPair {
  HostTime host;
  RigTime rig;
  double true_offset_ns = 0.0;       ///< R - H
  double estimated_offset_ns = 0.0;  ///< estimator's rig - host at H
  double estimate_sigma_ns = 0.0;
  [[nodiscard]] double residual_ns() const { return estimated_offset_ns - true_offset_ns; }
};

struct TruthCheckResult {
  std::vector<TruthPair> pairs;
  std::size_t unpaired_host = 0;
  double residual_mean_ns = 0.0;
  double residual_sd_ns = 0.0;
  double asymmetry_ns = 0.0;  ///< extra host->rig delay
  double asymmetry_sigma_ns = 0.0;
  /// Residuals after removing asymmetry/2 from the estimator (the correction, if applied).
  std::vector<double> corrected_residuals_ns;
};

/// Pairs each host edge with the rig edge the estimate predicts within `window`, then measures.
TruthCheckResult run_truth_check(const std::vector<EstimateAtEdge>& estimates, const std::vector<drivers::RigEdge>& rig,
                                 Duration window = milliseconds(100));

}  // namespace timerig::procedures::pps
