#pragma once
// A latency distribution rebuilt from a few stored quantiles (p50, p99, p99.9 of a calibration),
// for a budget stage whose record kept no histogram. Between the known quantiles the quantile
// function is linear; the tails are what the knots cannot tell, so they are kept short: below the
// lowest knot the first segment's spread is mirrored (never below zero), above the highest the last
// segment's slope continues to p = 1. The result is an empirical distribution of evenly spaced
// probabilities, so it passes through every stored quantile.

#include <optional>
#include <string>
#include <vector>

#include "core/stats/distribution.hpp"

namespace timerig::reports {

struct QuantileKnot {
  double p = 0;     ///< in (0, 1)
  double x_ns = 0;  ///< the value at that probability
};

/// Needs at least two knots of distinct probability, with values that do not decrease as p grows;
/// throws BadInput otherwise. `samples` sets the resolution (1/samples in probability).
stats::DistributionPtr distribution_through_quantiles(std::vector<QuantileKnot> knots, std::size_t samples = 10000);

/// The probability a quantity's quantile tag spells: "p50" -> 0.5, "p99" -> 0.99, "p999" -> 0.999,
/// "p5" -> 0.05; nothing for a tag that is not a quantile.
std::optional<double> quantile_of_tag(const std::string& tag);

}  // namespace timerig::reports
