#include "reports/grid_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/errors.hpp"

namespace timerig::reports {

namespace {
void normalize_and_trim(GridPmf& g, double drop_below) {
  std::size_t lo = 0;
  std::size_t hi = g.mass.size();
  while (lo < hi && g.mass[lo] <= drop_below) {
    ++lo;
  }
  while (hi > lo && g.mass[hi - 1] <= drop_below) {
    --hi;
  }
  if (lo == hi) {
    throw BadInput("latency distribution has no mass on the grid");
  }
  g.mass = std::vector<double>(g.mass.begin() + static_cast<std::ptrdiff_t>(lo),
                               g.mass.begin() + static_cast<std::ptrdiff_t>(hi));
  g.first_bin += static_cast<std::int64_t>(lo);
  const double total = std::accumulate(g.mass.begin(), g.mass.end(), 0.0);
  for (double& m : g.mass) {
    m /= total;
  }
}
}  // namespace

GridPmf GridPmf::from_distribution(const stats::Distribution& d, double step_ns) {
  GridPmf g;
  g.step_ns = step_ns;
  const auto first = static_cast<std::int64_t>(std::floor(d.lower_ns() / step_ns + 0.5));
  const auto last = static_cast<std::int64_t>(std::ceil(d.upper_ns() / step_ns + 0.5));
  g.first_bin = first;
  g.mass.resize(static_cast<std::size_t>(last - first + 1));
  double prev = d.cdf((static_cast<double>(first) - 0.5) * step_ns);
  // Mass at or below the lowest edge (a fixed delay's step, a truncated normal's atom at zero)
  // belongs to the first bin.
  for (std::size_t i = 0; i < g.mass.size(); ++i) {
    const double edge = (static_cast<double>(first + static_cast<std::int64_t>(i)) + 0.5) * step_ns;
    const double c = d.cdf(edge);
    g.mass[i] = std::max(0.0, c - prev) + (i == 0 ? prev : 0.0);
    prev = c;
  }
  g.mass.back() += std::max(0.0, 1.0 - prev);
  normalize_and_trim(g, 0.0);
  return g;
}

GridPmf GridPmf::from_histogram(const std::vector<double>& centres_ns, const std::vector<double>& counts,
                                double step_ns) {
  if (centres_ns.empty() || centres_ns.size() != counts.size()) {
    throw BadInput("histogram needs as many counts as bins, and at least one bin");
  }
  const auto [mn, mx] = std::minmax_element(centres_ns.begin(), centres_ns.end());
  GridPmf g;
  g.step_ns = step_ns;
  g.first_bin = static_cast<std::int64_t>(std::floor(*mn / step_ns + 0.5));
  g.mass.assign(static_cast<std::size_t>(std::floor(*mx / step_ns + 0.5) - static_cast<double>(g.first_bin)) + 1, 0.0);
  for (std::size_t i = 0; i < centres_ns.size(); ++i) {
    if (counts[i] < 0 || !std::isfinite(counts[i])) {
      throw BadInput(fmt::format("histogram count {} is not a non-negative number", counts[i]));
    }
    const auto bin = static_cast<std::int64_t>(std::floor(centres_ns[i] / step_ns + 0.5));
    g.mass[static_cast<std::size_t>(bin - g.first_bin)] += counts[i];
  }
  normalize_and_trim(g, 0.0);
  return g;
}

double GridPmf::cdf(double x_ns) const {
  double acc = 0.0;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    const double lo = (static_cast<double>(first_bin + static_cast<std::int64_t>(i)) - 0.5) * step_ns;
    if (x_ns < lo) {
      return acc;
    }
    if (x_ns < lo + step_ns) {
      return acc + mass[i] * (x_ns - lo) / step_ns;
    }
    acc += mass[i];
  }
  return 1.0;
}

double GridPmf::quantile_ns(double p) const {
  p = std::clamp(p, 0.0, 1.0);
  double acc = 0.0;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    if (mass[i] > 0 && acc + mass[i] >= p) {
      const double lo = (static_cast<double>(first_bin + static_cast<std::int64_t>(i)) - 0.5) * step_ns;
      return lo + (p - acc) / mass[i] * step_ns;
    }
    acc += mass[i];
  }
  return upper_ns();
}

double GridPmf::mean_ns() const {
  double m = 0.0;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    m += mass[i] * static_cast<double>(first_bin + static_cast<std::int64_t>(i)) * step_ns;
  }
  return m;
}

GridPmf convolve(const GridPmf& a, const GridPmf& b, double drop_below) {
  if (std::abs(a.step_ns - b.step_ns) > 1e-9 * a.step_ns) {
    throw std::logic_error("convolve: grids of different steps");
  }
  GridPmf out;
  out.step_ns = a.step_ns;
  out.first_bin = a.first_bin + b.first_bin;
  out.mass.assign(a.mass.size() + b.mass.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.mass.size(); ++i) {
    const double ai = a.mass[i];
    if (ai == 0.0) {
      continue;
    }
    double* dst = out.mass.data() + i;
    for (std::size_t j = 0; j < b.mass.size(); ++j) {
      dst[j] += ai * b.mass[j];
    }
  }
  normalize_and_trim(out, drop_below);
  return out;
}

Duration GridDistribution::sample(sim::Rng& rng) const {
  return Duration{static_cast<std::int64_t>(std::llround(std::max(0.0, pmf_.quantile_ns(rng.uniform()))))};
}

nlohmann::json GridDistribution::to_json() const {
  return {{"dist", "grid"}, {"from", origin_}, {"step_ms", pmf_.step_ns * 1e-6}, {"bins", pmf_.mass.size()}};
}

std::string GridDistribution::describe() const {
  return fmt::format("histogram from {} ({} bins of {} ms)", origin_, pmf_.mass.size(), pmf_.step_ns * 1e-6);
}

}  // namespace timerig::reports
