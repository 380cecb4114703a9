#include "core/stats/latency_histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace timerig::stats {

namespace {
constexpr std::int64_t kLinear = 2 * LatencyHistogram::kSubBuckets;  // exact region [0, 1024)
constexpr int kLinearBits = std::bit_width(static_cast<std::uint64_t>(kLinear - 1));
}  // namespace

std::size_t LatencyHistogram::index_of(std::int64_t ns) {
  if (ns < kLinear) {
    return static_cast<std::size_t>(ns);
  }
  const auto v = static_cast<std::uint64_t>(ns);
  const int shift = std::bit_width(v) - kLinearBits;
  const auto mantissa = static_cast<std::int64_t>(v >> static_cast<unsigned>(shift));  // in [512, 1024)
  return static_cast<std::size_t>(kLinear + (shift - 1) * kSubBuckets + (mantissa - kSubBuckets));
}

std::int64_t LatencyHistogram::lower_bound_of(std::size_t index) {
  const auto i = static_cast<std::int64_t>(index);
  if (i < kLinear) {
    return i;
  }
  const std::int64_t shift = (i - kLinear) / kSubBuckets + 1;
  const std::int64_t mantissa = (i - kLinear) % kSubBuckets + kSubBuckets;
  return mantissa << shift;
}

std::int64_t LatencyHistogram::width_of(std::size_t index) {
  const auto i = static_cast<std::int64_t>(index);
  return i < kLinear ? 1 : std::int64_t{1} << ((i - kLinear) / kSubBuckets + 1);
}

void LatencyHistogram::add(Duration value) { add_ns(value.count()); }

void LatencyHistogram::add_ns(std::int64_t ns) {
  // Negative latencies are a causality error upstream; clamp to zero rather than corrupt the bins,
  // and keep min at the true (negative) value so the error stays visible in the summary.
  const std::size_t idx = index_of(std::max<std::int64_t>(ns, 0));
  if (idx >= counts_.size()) {
    counts_.resize(idx + 1, 0);
  }
  ++counts_[idx];
  min_ = count_ == 0 ? ns : std::min(min_, ns);
  max_ = count_ == 0 ? ns : std::max(max_, ns);
  ++count_;
  sum_ += ns;
}

void LatencyHistogram::merge(const LatencyHistogram& other) {
  if (other.count_ == 0) {
    return;
  }
  if (other.counts_.size() > counts_.size()) {
    counts_.resize(other.counts_.size(), 0);
  }
  for (std::size_t i = 0; i < other.counts_.size(); ++i) {
    counts_[i] += other.counts_[i];
  }
  min_ = count_ == 0 ? other.min_ : std::min(min_, other.min_);
  max_ = count_ == 0 ? other.max_ : std::max(max_, other.max_);
  count_ += other.count_;
  sum_ += other.sum_;
}

void LatencyHistogram::clear() { *this = LatencyHistogram{}; }

double LatencyHistogram::mean_ns() const {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_ / static_cast<long double>(count_));
}

double LatencyHistogram::quantile_ns(double p) const {
  if (count_ == 0) {
    return 0.0;
  }
  p = std::clamp(p, 0.0, 1.0);
  // Rank of the sample sought (1-based), then interpolate inside its bucket assuming the bucket's
  // samples are spread evenly over it.
  const double rank = std::max(1.0, std::ceil(p * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    if (counts_[i] == 0) {
      continue;
    }
    if (static_cast<double>(seen + counts_[i]) >= rank) {
      const double within = (rank - static_cast<double>(seen) - 0.5) / static_cast<double>(counts_[i]);
      const double value = static_cast<double>(lower_bound_of(i)) + within * static_cast<double>(width_of(i));
      return std::clamp(value, static_cast<double>(min_), static_cast<double>(max_));
    }
    seen += counts_[i];
  }
  return static_cast<double>(max_);
}

nlohmann::json LatencyHistogram::summary_json(double unit_ns) const {
  return nlohmann::json{{"n", count_},
                        {"mean", mean_ns() / unit_ns},
                        {"min", static_cast<double>(min_) / unit_ns},
                        {"p50", quantile_ns(0.50) / unit_ns},
                        {"p90", quantile_ns(0.90) / unit_ns},
                        {"p99", quantile_ns(0.99) / unit_ns},
                        {"p999", quantile_ns(0.999) / unit_ns},
                        {"max", static_cast<double>(max_) / unit_ns}};
}

nlohmann::json LatencyHistogram::buckets_json() const {
  auto out = nlohmann::json::array();
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    if (counts_[i] != 0) {
      out.push_back({lower_bound_of(i), width_of(i), counts_[i]});
    }
  }
  return out;
}

double sample_quantile(std::vector<double> values, double p) {
  if (values.empty()) {
    throw std::invalid_argument("sample_quantile of an empty sample");
  }
  std::sort(values.begin(), values.end());
  const double h = (static_cast<double>(values.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace timerig::stats
