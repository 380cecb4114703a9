#include "procedures/pps/correlated_mean.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace timerig::pps {

namespace {

constexpr double kZ975 = 1.959963984540054;
// Fewest effective samples credited: the t expansion below holds to 2 % from 2 degrees of freedom.
constexpr double kMinEffectiveSamples = 3.0;

/// Two-sided 95 % Student-t quantile over the normal one, for `dof` >= 2 degrees of freedom: the
/// Cornish-Fisher expansion of t in 1/dof (Abramowitz & Stegun 26.7.5).
double t_widening(double dof) {
  const double z = kZ975;
  const double z2 = z * z;
  const double g1 = (z2 + 1) * z / 4;
  const double g2 = ((5 * z2 + 16) * z2 + 3) * z / 96;
  const double g3 = (((3 * z2 + 19) * z2 + 17) * z2 - 15) * z / 384;
  const double g4 = ((((79 * z2 + 776) * z2 + 1482) * z2 - 1920) * z2 - 945) * z / 92160;
  const double v = 1.0 / dof;
  return (z + v * (g1 + v * (g2 + v * (g3 + v * g4)))) / z;
}

}  // namespace

CorrelatedMean correlated_mean(const std::vector<double>& x) {
  CorrelatedMean out;
  const std::size_t n = x.size();
  if (n == 0) {
    return out;
  }
  for (const double v : x) {
    out.mean += v / static_cast<double>(n);
  }
  out.effective_samples = static_cast<double>(n);
  if (n < 2) {
    return out;
  }
  std::vector<double> d(n);
  double c0 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = x[i] - out.mean;
    c0 += d[i] * d[i];
  }
  c0 /= static_cast<double>(n);
  out.sd = std::sqrt(c0 * static_cast<double>(n) / static_cast<double>(n - 1));
  if (c0 <= 0) {
    return out;
  }
  const auto autocovariance = [&](std::size_t lag) {
    double c = 0;
    for (std::size_t i = 0; i + lag < n; ++i) {
      c += d[i] * d[i + lag];
    }
    return c / static_cast<double>(n);
  };
  // tau = -1 + 2 * sum of Gamma_m, Gamma_m = rho(2m) + rho(2m+1), while Gamma_m > 0 and not rising
  // (the initial monotone sequence), so the noisy tail of the autocorrelation is left out.
  double tau = -1.0;
  double previous = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; 2 * m + 1 < n; ++m) {
    const double gamma = (autocovariance(2 * m) + autocovariance(2 * m + 1)) / c0;
    if (gamma <= 0) {
      break;
    }
    const double g = std::min(gamma, previous);
    tau += 2.0 * g;
    previous = g;
  }
  // A series whose mean absorbs nearly all of its variance tells little about it: never credit it
  // with fewer than kMinEffectiveSamples.
  out.tau = std::clamp(tau, 1.0, std::max(1.0, static_cast<double>(n) / kMinEffectiveSamples));
  out.effective_samples = static_cast<double>(n) / out.tau;
  const double var_mean = c0 * out.tau / (static_cast<double>(n) - out.tau);
  out.sigma = std::sqrt(var_mean) * t_widening(out.effective_samples - 1.0);
  return out;
}

}  // namespace timerig::pps
