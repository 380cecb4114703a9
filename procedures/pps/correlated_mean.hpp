#pragma once
// The mean of a serially correlated series and its honest uncertainty. Consecutive residuals of a
// clock-sync estimate against PPS truth share most of the estimator's fit window, so they are far
// from independent: the mean's variance is the white-noise one times the integrated
// autocorrelation time tau (in samples), taken here from the series' own autocorrelation with
// Geyer's initial positive sequence (sums of adjacent lag pairs, cut at the first that is not
// positive). The sample variance about the sample mean misses the part of the variance that the
// mean itself absorbs, so var(mean) = s^2 tau / (n - tau); with few effective samples the interval
// is widened to Student's t.

#include <cstddef>
#include <vector>

namespace timerig::pps {

struct CorrelatedMean {
  double mean = 0.0;
  double sigma = 0.0;  ///< one sigma of the mean (t-widened so that +-1.96 sigma holds 95 %)
  double sd = 0.0;     ///< sample standard deviation of the series
  double tau = 1.0;    ///< integrated autocorrelation time, in samples (1: independent)
  double effective_samples = 0.0;
};

/// Mean of `x` and its uncertainty; a series of fewer than two values has sigma 0 and tau 1.
CorrelatedMean correlated_mean(const std::vector<double>& x);

}  // namespace timerig::pps
