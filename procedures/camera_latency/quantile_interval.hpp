#pragma once
// The distribution-free 95 % interval of a population quantile from a sample: the order statistics
// X_(l) <= x_p <= X_(u) whose ranks the binomial distribution of "sample values below x_p" puts
// 2.5 % beyond each side. A rank past the sample (the upper rank of a high quantile of a small
// sample, e.g. p99.9 of fewer than ~3700 values) means the sample cannot bound that side: it is
// reported unbounded, never clamped at the sample's extreme.

#include <optional>
#include <string>
#include <vector>

namespace timerig::procedures::camera_latency {

struct QuantileInterval {
  double value = 0.0;          ///< the sample quantile (type 7)
  std::optional<double> low;   ///< nothing: unbounded below
  std::optional<double> high;  ///< nothing: unbounded above
  /// One sigma, (high - low) / 3.92, when both sides are bounded.
  [[nodiscard]] std::optional<double> sigma() const;
  /// Why a side is unbounded (empty when both are bounded).
  std::string unbounded_reason;
};

/// `sorted` ascending, p in (0, 1).
QuantileInterval quantile_interval(const std::vector<double>& sorted, double p);

/// The interval widened by a shift `sigma` shared by every value of the sample (a calibration
/// offset subtracted from all of them): each bounded side's half-width and 1.96 sigma add in
/// quadrature.
QuantileInterval widen(QuantileInterval q, double sigma);

}  // namespace timerig::procedures::camera_latency
