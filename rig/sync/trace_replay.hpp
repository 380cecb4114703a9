#pragma once
// Runs an estimator over a synthetic trace and scores it against the trace's ground truth: after
// each exchange the estimate is asked for at that exchange's t4 (the moment its answer exists), as
// a user of the estimator would. Of a trace sent in bursts, the fastest exchange of each burst is
// what the estimator gets, as the host's clock sync does.

#include <cstddef>
#include <optional>
#include <vector>

#include "rig/sync/clock_sync_estimator.hpp"
#include "rig/sync/exchange_trace.hpp"

namespace timerig::rig {

struct ReplayPoint {
  double t_s = 0;       ///< host time of the evaluation
  double error_ns = 0;  ///< published offset - true offset
  double sigma_ns = 0;  ///< published one-sigma uncertainty
  bool converged = false;
  bool used = false;  ///< the exchange was its burst's fastest and add() accepted it
};

struct ReplayResult {
  std::vector<ReplayPoint> points;
  /// Host time at which `converged` first became true.
  std::optional<double> first_converged_s;

  /// p-quantile of |error| over the points at or after `from_s` that are published as converged.
  [[nodiscard]] double abs_error_quantile_ns(double p, double from_s = 0) const;
  /// Fraction of converged points at or after `from_s` with |error| <= k sigma.
  [[nodiscard]] double coverage(double k, double from_s = 0) const;
  /// Converged points at or after `from_s`.
  [[nodiscard]] std::size_t converged_count(double from_s = 0) const;
};

ReplayResult replay(ClockSyncEstimator& estimator, const ExchangeTrace& trace);

}  // namespace timerig::rig
