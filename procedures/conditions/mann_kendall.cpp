#include "procedures/conditions/mann_kendall.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/stats/latency_histogram.hpp"
#include "core/stats/normal_quantile.hpp"

namespace timerig::procedures::conditions {

TrendTest mann_kendall(const std::vector<double>& x) {
  TrendTest t;
  t.n = x.size();
  if (t.n < 4) {
    return t;
  }
  std::vector<double> slopes;
  slopes.reserve(t.n * (t.n - 1) / 2);
  for (std::size_t i = 0; i < t.n; ++i) {
    for (std::size_t j = i + 1; j < t.n; ++j) {
      const double d = x[j] - x[i];
      t.s += (d > 0) - (d < 0);
      slopes.push_back(d / static_cast<double>(j - i));
    }
  }
  std::map<double, std::size_t> ties;
  for (const double v : x) {
    ++ties[v];
  }
  const auto n = static_cast<double>(t.n);
  double var = n * (n - 1) * (2 * n + 5);
  for (const auto& [v, count] : ties) {
    const auto c = static_cast<double>(count);
    var -= c * (c - 1) * (2 * c + 5);
  }
  t.variance = var / 18.0;
  if (t.variance > 0) {
    const double corrected = t.s > 0 ? t.s - 1 : t.s < 0 ? t.s + 1 : 0.0;
    t.z = corrected / std::sqrt(t.variance);
    t.p_value = 2.0 * (1.0 - stats::normal_cdf(std::abs(t.z)));
  }
  t.sen_slope = stats::sample_quantile(std::move(slopes), 0.5);
  return t;
}

}  // namespace timerig::procedures::conditions
