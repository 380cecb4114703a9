#pragma once
// The Mann-Kendall test for a monotonic trend in a series (here: the p99 of successive endurance
// windows), with the tie correction of its variance, and Sen's slope (the median of pairwise
// slopes) as the size of the trend. Distribution-free: latency percentiles are not normal.

#include <cstddef>
#include <vector>

namespace timerig::procedures::conditions {

struct TrendTest {
  std::size_t n = 0;
  double s = 0;          ///< Σ sign(x_j - x_i), i < j
  double variance = 0;   ///< Var(S) under no trend, tie-corrected
  double z = 0;          ///< continuity-corrected normal score
  double p_value = 1.0;  ///< two-sided
  double sen_slope = 0;  ///< per index step
};

/// Needs at least 4 values for a meaningful test; fewer give p_value 1.
TrendTest mann_kendall(const std::vector<double>& values);

}  // namespace timerig::procedures::conditions
