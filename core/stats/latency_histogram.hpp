#pragma once
// A streaming latency histogram with bounded memory and bounded relative error (log-linear buckets
// in the style of HdrHistogram): exact below 1024 ns, then 512 buckets per octave, so any quantile
// is within 0.2 % of the true sample quantile. Count, sum, min and max are exact. Endurance runs
// feed millions of samples into one of these without growing.

#include <cstdint>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/time/duration.hpp"

namespace timerig::stats {

class LatencyHistogram {
 public:
  void add(Duration value);
  void add_ns(std::int64_t ns);
  void merge(const LatencyHistogram& other);
  void clear();

  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] bool empty() const { return count_ == 0; }
  [[nodiscard]] double mean_ns() const;
  [[nodiscard]] std::int64_t min_ns() const { return min_; }
  [[nodiscard]] std::int64_t max_ns() const { return max_; }
  /// The p-quantile (p in [0, 1]) in ns; 0 when empty.
  [[nodiscard]] double quantile_ns(double p) const;

  /// {"n", "mean", "p50", "p90", "p99", "p999", "max", "min"} in the given unit (1e3 for µs).
  [[nodiscard]] nlohmann::json summary_json(double unit_ns) const;
  /// Non-empty buckets as [[lower_ns, width_ns, count], ...] for records and plots.
  [[nodiscard]] nlohmann::json buckets_json() const;
  [[nodiscard]] std::size_t memory_buckets() const { return counts_.size(); }

  static constexpr std::int64_t kSubBuckets = 512;

 private:
  static std::size_t index_of(std::int64_t ns);
  static std::int64_t lower_bound_of(std::size_t index);
  static std::int64_t width_of(std::size_t index);

  std::vector<std::uint64_t> counts_;
  std::uint64_t count_ = 0;
  long double sum_ = 0;
  std::int64_t min_ = 0;
  std::int64_t max_ = 0;
};

/// Exact quantile of a sample (linear interpolation between order statistics, "type 7").
double sample_quantile(std::vector<double> values, double p);

}  // namespace timerig::stats
