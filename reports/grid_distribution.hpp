#pragma once
// A latency distribution held as probability mass on a uniform grid: the form in which budget
// stages are convolved, and in which a recorded histogram becomes a stage. Bin k holds the mass of
// [(k - 1/2) h, (k + 1/2) h) (centred bins, so the sum of two grid variables is exact on the grid);
// within a bin the mass is spread uniformly for CDF and quantile.

#include <cstdint>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/stats/distribution.hpp"

namespace timerig::reports {

struct GridPmf {
  double step_ns = 1000.0;
  std::int64_t first_bin = 0;  ///< index of mass[0]
  std::vector<double> mass;    ///< sums to 1

  /// Discretizes `d` on a grid of `step_ns` from its CDF (no sampling).
  static GridPmf from_distribution(const stats::Distribution& d, double step_ns);
  /// From histogram bins (centres and counts, in ns), re-binned onto a grid of `step_ns`.
  static GridPmf from_histogram(const std::vector<double>& centres_ns, const std::vector<double>& counts,
                                double step_ns);

  [[nodiscard]] double cdf(double x_ns) const;
  [[nodiscard]] double quantile_ns(double p) const;
  [[nodiscard]] double mean_ns() const;
  [[nodiscard]] double lower_ns() const { return (static_cast<double>(first_bin) - 0.5) * step_ns; }
  [[nodiscard]] double upper_ns() const {
    return (static_cast<double>(first_bin + static_cast<std::int64_t>(mass.size())) - 0.5) * step_ns;
  }
};

/// The distribution of the sum of two independent grid variables of the same step (discrete
/// convolution; mass below `drop_below` at either end is trimmed and renormalized).
GridPmf convolve(const GridPmf& a, const GridPmf& b, double drop_below = 1e-15);

/// A Distribution over a grid PMF, so a recorded histogram can stand wherever a parsed one can.
class GridDistribution final : public stats::Distribution {
 public:
  explicit GridDistribution(GridPmf pmf, std::string origin) : pmf_(std::move(pmf)), origin_(std::move(origin)) {}
  [[nodiscard]] Duration sample(sim::Rng& rng) const override;
  [[nodiscard]] double mean_ns() const override { return pmf_.mean_ns(); }
  [[nodiscard]] double cdf(double x_ns) const override { return pmf_.cdf(x_ns); }
  [[nodiscard]] double quantile_ns(double p) const override { return pmf_.quantile_ns(p); }
  [[nodiscard]] double lower_ns() const override { return std::max(0.0, pmf_.lower_ns()); }
  [[nodiscard]] double upper_ns() const override { return pmf_.upper_ns(); }
  [[nodiscard]] nlohmann::json to_json() const override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] const GridPmf& pmf() const { return pmf_; }

 private:
  GridPmf pmf_;
  std::string origin_;
};

}  // namespace timerig::reports
