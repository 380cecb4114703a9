#pragma once
// The sync truth check: one PPS edge seen by the rig (rig clock) and by the host (canonical clock) is
// one instant in two clocks. The host stamps it late by its stamping latency L (an interrupt, a
// driver: a declared property of the bench), the rig's input capture on the edge itself, so
// R - (H - L) is the true rig - host offset at the edge's instant H - L. The ping-pong estimator's
// offset there minus that truth is the estimator's own error. A ping-pong exchange assumes equal
// one-way delays; when host->rig takes `a` longer, its offset is biased by +a/2, so the mean
// residual reveals the link asymmetry: a = 2 * mean residual. Its uncertainty comes from the
// residuals' own autocorrelation (consecutive residuals share the estimator's fit window) and from
// the declared latency's.

#include <optional>
#include <vector>

#include "core/time/clock_model.hpp"
#include "drivers/edges/edge.hpp"

namespace timerig::pps {

/// The estimator's view at one host PPS edge (captured when the edge was processed).
struct EstimateAtEdge {
  HostTime host;
  ClockModel<domain::Host, domain::Rig> model;
  Duration uncertainty{0};
  /// The estimate's ping-pong error bound there, whatever the asymmetry (rig::SyncErrorBound).
  std::optional<Duration> error_bound;
};

struct TruthPair {
  HostTime host;
  RigTime rig;
  double true_offset_ns = 0.0;       ///< R - (H - L)
  double estimated_offset_ns = 0.0;  ///< estimator's rig - host at H - L
  double estimate_sigma_ns = 0.0;
  std::optional<double> error_bound_ns;
  [[nodiscard]] double residual_ns() const { return estimated_offset_ns - true_offset_ns; }
};

/// How late the host stamps a PPS edge: declared by the bench (`pps.host_latency_us`, one sigma
/// `pps.host_latency_sigma_us`).
struct HostStampLatency {
  Duration latency{0};
  Duration sigma{0};
};

struct TruthCheckResult {
  std::vector<TruthPair> pairs;
  std::size_t unpaired_host = 0;
  double residual_mean_ns = 0.0;
  double residual_sd_ns = 0.0;
  /// One sigma of the mean residual from the residuals' scatter and autocorrelation alone.
  double residual_mean_sigma_ns = 0.0;
  /// Integrated autocorrelation time of the residuals, in edges, and the effective samples.
  double residual_correlation_edges = 1.0;
  double effective_samples = 0.0;
  HostStampLatency host_latency;
  double asymmetry_ns = 0.0;  ///< extra host->rig delay
  double asymmetry_sigma_ns = 0.0;
  /// Residuals after removing asymmetry/2 from the estimator (the correction, if applied).
  std::vector<double> corrected_residuals_ns;
};

/// Pairs each host edge with the rig edge the estimate predicts within `window`, then measures.
TruthCheckResult run_truth_check(const std::vector<EstimateAtEdge>& estimates, const std::vector<drivers::RigEdge>& rig,
                                 HostStampLatency host_latency = {}, Duration window = milliseconds(100));

}  // namespace timerig::pps
