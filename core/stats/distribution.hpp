#pragma once
// Latency distributions: what a mock draws its delays from, and what a budget composes. Each knows
// its own analytic truth (mean, CDF, quantiles) so tests can compare an estimate against it.
//
// YAML forms: {dist: fixed, value_ms}, {dist: uniform, min_ms, max_ms},
// {dist: normal, mean_ms, sd_ms}, {dist: lognormal, median_ms, sigma}, {dist: empirical, samples_ms: [..]},
// each with _us in place of _ms where finer values read better. Latencies are never negative: a
// normal stage is truncated at zero (the mass below is put at zero, and the CDF says so).

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/config/config_node.hpp"
#include "core/sim/rng.hpp"
#include "core/time/duration.hpp"

namespace timerig::stats {

class Distribution {
 public:
  virtual ~Distribution() = default;
  [[nodiscard]] virtual Duration sample(sim::Rng& rng) const = 0;
  [[nodiscard]] virtual double mean_ns() const = 0;
  /// P(X <= x) for x in ns.
  [[nodiscard]] virtual double cdf(double x_ns) const = 0;
  [[nodiscard]] virtual double quantile_ns(double p) const = 0;
  /// Smallest and largest values with non-negligible mass (support, or 1e-9 tails), in ns.
  [[nodiscard]] virtual double lower_ns() const = 0;
  [[nodiscard]] virtual double upper_ns() const = 0;
  /// The YAML/JSON form this distribution was written in (units in ms).
  [[nodiscard]] virtual nlohmann::json to_json() const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
};

using DistributionPtr = std::shared_ptr<const Distribution>;

DistributionPtr make_fixed(Duration value);
DistributionPtr make_uniform(Duration min, Duration max);
DistributionPtr make_normal(Duration mean, Duration sd);
DistributionPtr make_lognormal(Duration median, double sigma);
DistributionPtr make_empirical(std::vector<Duration> samples);

/// Reads a distribution from its YAML map; every malformed form names its key. `extra_keys` are
/// other keys the surrounding map may hold (a budget stage's `name`, say); any other key fails.
DistributionPtr parse_distribution(const config::ConfigNode& node, const std::vector<std::string>& extra_keys = {});
/// The keys a distribution map may use (so a stage map can add its own, like `name`).
const std::vector<std::string>& distribution_keys();

}  // namespace timerig::stats
