#pragma once
// Standard normal CDF and its inverse, for the analytic quantiles of the normal and lognormal
// latency models (the truth that mocked-procedure tests compare against).

namespace timerig::stats {

double normal_cdf(double z);
/// Inverse of normal_cdf for p in (0, 1); relative error below 1e-9 (Acklam's rational
/// approximation refined by one Halley step).
double normal_quantile(double p);

}  // namespace timerig::stats
