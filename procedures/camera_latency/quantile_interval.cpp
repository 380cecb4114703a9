#include "procedures/camera_latency/quantile_interval.hpp"

#include <cmath>

#include <fmt/format.h>

#include "core/stats/latency_histogram.hpp"

namespace timerig::procedures::camera_latency {

namespace {

constexpr double kZ95 = 1.959963984540054;
constexpr double kTail = 0.025;

/// P(B <= k) for k = 0..n of B ~ Binomial(n, p), from the pmf's recurrence in log space.
std::vector<double> binomial_cdf(std::size_t n, double p) {
  std::vector<double> cdf(n + 1);
  const double log_ratio = std::log(p) - std::log1p(-p);
  double log_pmf = static_cast<double>(n) * std::log1p(-p);
  double sum = 0.0;
  for (std::size_t k = 0; k <= n; ++k) {
    sum += std::exp(log_pmf);
    cdf[k] = sum;
    log_pmf += std::log(static_cast<double>(n - k)) - std::log(static_cast<double>(k + 1)) + log_ratio;
  }
  return cdf;
}

}  // namespace

std::optional<double> QuantileInterval::sigma() const {
  if (!low || !high) {
    return std::nullopt;
  }
  return (*high - *low) / (2.0 * kZ95);
}

QuantileInterval quantile_interval(const std::vector<double>& sorted, double p) {
  QuantileInterval q;
  const std::size_t n = sorted.size();
  if (n == 0) {
    q.unbounded_reason = "no sample";
    return q;
  }
  q.value = stats::sample_quantile(sorted, p);
  // B = how many of the n values fall below x_p. X_(l) > x_p exactly when B < l, and X_(u) < x_p
  // exactly when B >= u (ranks from 1): the largest l with P(B <= l - 1) <= 2.5 % and the smallest
  // u with P(B <= u - 1) >= 97.5 %.
  const auto cdf = binomial_cdf(n, p);
  for (std::size_t l = n; l >= 1; --l) {
    if (cdf[l - 1] <= kTail) {
      q.low = sorted[l - 1];
      break;
    }
  }
  for (std::size_t u = 1; u <= n; ++u) {
    if (cdf[u - 1] >= 1.0 - kTail) {
      q.high = sorted[u - 1];
      break;
    }
  }
  if (!q.high && !q.low) {
    q.unbounded_reason = fmt::format("{} values cannot bound the p{:g} from either side", n, 100 * p);
  } else if (!q.high) {
    q.unbounded_reason = fmt::format(
        "{} values cannot bound the p{:g} from above: its 95 % upper order statistic would rank beyond the sample", n,
        100 * p);
  } else if (!q.low) {
    q.unbounded_reason = fmt::format(
        "{} values cannot bound the p{:g} from below: its 95 % lower order statistic would rank before the sample", n,
        100 * p);
  }
  return q;
}

QuantileInterval widen(QuantileInterval q, double sigma) {
  const double shift = kZ95 * sigma;
  if (q.low) {
    q.low = q.value - std::hypot(q.value - *q.low, shift);
  }
  if (q.high) {
    q.high = q.value + std::hypot(*q.high - q.value, shift);
  }
  return q;
}

}  // namespace timerig::procedures::camera_latency
