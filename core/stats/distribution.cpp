#include "core/stats/distribution.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/stats/normal_quantile.hpp"

namespace timerig::stats {

namespace {

double ms(double ns) { return ns * 1e-6; }

class Fixed final : public Distribution {
 public:
  explicit Fixed(Duration v) : v_(static_cast<double>(v.count())) {}
  Duration sample(sim::Rng& /*rng*/) const override { return Duration{static_cast<std::int64_t>(v_)}; }
  double mean_ns() const override { return v_; }
  double cdf(double x) const override { return x >= v_ ? 1.0 : 0.0; }
  double quantile_ns(double /*p*/) const override { return v_; }
  double lower_ns() const override { return v_; }
  double upper_ns() const override { return v_; }
  nlohmann::json to_json() const override { return {{"dist", "fixed"}, {"value_ms", ms(v_)}}; }
  std::string describe() const override { return fmt::format("fixed {} ms", ms(v_)); }

 private:
  double v_;
};

class Uniform final : public Distribution {
 public:
  Uniform(Duration lo, Duration hi) : lo_(static_cast<double>(lo.count())), hi_(static_cast<double>(hi.count())) {}
  Duration sample(sim::Rng& rng) const override { return Duration{std::llround(rng.uniform(lo_, hi_))}; }
  double mean_ns() const override { return 0.5 * (lo_ + hi_); }
  double cdf(double x) const override {
    return hi_ == lo_ ? (x >= lo_ ? 1.0 : 0.0) : std::clamp((x - lo_) / (hi_ - lo_), 0.0, 1.0);
  }
  double quantile_ns(double p) const override { return lo_ + std::clamp(p, 0.0, 1.0) * (hi_ - lo_); }
  double lower_ns() const override { return lo_; }
  double upper_ns() const override { return hi_; }
  nlohmann::json to_json() const override { return {{"dist", "uniform"}, {"min_ms", ms(lo_)}, {"max_ms", ms(hi_)}}; }
  std::string describe() const override { return fmt::format("uniform {}–{} ms", ms(lo_), ms(hi_)); }

 private:
  double lo_;
  double hi_;
};

class Normal final : public Distribution {
 public:
  Normal(Duration mean, Duration sd) : mu_(static_cast<double>(mean.count())), sd_(static_cast<double>(sd.count())) {}
  Duration sample(sim::Rng& rng) const override { return Duration{std::llround(std::max(0.0, rng.normal(mu_, sd_)))}; }
  double mean_ns() const override {
    if (sd_ <= 0) {
      return std::max(mu_, 0.0);
    }
    // Mean of max(0, X): mu * Phi(mu/sd) + sd * phi(mu/sd).
    const double z = mu_ / sd_;
    const double phi = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
    return mu_ * normal_cdf(z) + sd_ * phi;
  }
  double cdf(double x) const override {
    if (x < 0) {
      return 0.0;
    }
    return sd_ <= 0 ? (x >= mu_ ? 1.0 : 0.0) : normal_cdf((x - mu_) / sd_);
  }
  double quantile_ns(double p) const override {
    if (sd_ <= 0) {
      return std::max(mu_, 0.0);
    }
    p = std::clamp(p, 1e-12, 1 - 1e-12);
    return std::max(0.0, mu_ + sd_ * normal_quantile(p));
  }
  double lower_ns() const override { return std::max(0.0, mu_ - 6 * sd_); }
  double upper_ns() const override { return std::max(0.0, mu_ + 6 * sd_); }
  nlohmann::json to_json() const override { return {{"dist", "normal"}, {"mean_ms", ms(mu_)}, {"sd_ms", ms(sd_)}}; }
  std::string describe() const override { return fmt::format("normal {} ± {} ms", ms(mu_), ms(sd_)); }

 private:
  double mu_;
  double sd_;
};

class LogNormal final : public Distribution {
 public:
  LogNormal(Duration median, double sigma) : median_(static_cast<double>(median.count())), sigma_(sigma) {}
  Duration sample(sim::Rng& rng) const override {
    return Duration{std::llround(median_ * std::exp(rng.normal(0.0, sigma_)))};
  }
  double mean_ns() const override { return median_ * std::exp(0.5 * sigma_ * sigma_); }
  double cdf(double x) const override {
    if (x <= 0) {
      return 0.0;
    }
    return sigma_ <= 0 ? (x >= median_ ? 1.0 : 0.0) : normal_cdf(std::log(x / median_) / sigma_);
  }
  double quantile_ns(double p) const override {
    p = std::clamp(p, 1e-12, 1 - 1e-12);
    return median_ * std::exp(sigma_ * normal_quantile(p));
  }
  double lower_ns() const override { return median_ * std::exp(-6 * sigma_); }
  double upper_ns() const override { return median_ * std::exp(6 * sigma_); }
  nlohmann::json to_json() const override {
    return {{"dist", "lognormal"}, {"median_ms", ms(median_)}, {"sigma", sigma_}};
  }
  std::string describe() const override { return fmt::format("lognormal median {} ms, sigma {}", ms(median_), sigma_); }

 private:
  double median_;
  double sigma_;
};

class Empirical final : public Distribution {
 public:
  explicit Empirical(std::vector<Duration> samples) {
    for (const auto s : samples) {
      sorted_.push_back(static_cast<double>(s.count()));
    }
    std::sort(sorted_.begin(), sorted_.end());
  }
  Duration sample(sim::Rng& rng) const override {
    const auto i = static_cast<std::size_t>(rng.uniform(0.0, static_cast<double>(sorted_.size())));
    return Duration{static_cast<std::int64_t>(sorted_[std::min(i, sorted_.size() - 1)])};
  }
  double mean_ns() const override {
    double s = 0;
    for (const double v : sorted_) {
      s += v;
    }
    return s / static_cast<double>(sorted_.size());
  }
  // The empirical distribution puts mass 1/n on each sample: its CDF is a step function.
  double cdf(double x) const override {
    const auto n = std::upper_bound(sorted_.begin(), sorted_.end(), x) - sorted_.begin();
    return static_cast<double>(n) / static_cast<double>(sorted_.size());
  }
  double quantile_ns(double p) const override {
    const auto n = static_cast<double>(sorted_.size());
    const auto k = static_cast<std::size_t>(std::clamp(std::ceil(p * n) - 1.0, 0.0, n - 1.0));
    return sorted_[k];
  }
  double lower_ns() const override { return sorted_.front(); }
  double upper_ns() const override { return sorted_.back(); }
  nlohmann::json to_json() const override {
    auto samples = nlohmann::json::array();
    for (const double v : sorted_) {
      samples.push_back(ms(v));
    }
    return {{"dist", "empirical"}, {"samples_ms", samples}};
  }
  std::string describe() const override { return fmt::format("empirical, {} samples", sorted_.size()); }

 private:
  std::vector<double> sorted_;
};

// Reads `<base>_ms` or `<base>_us` (exactly one of them) as a duration.
Duration read_time(const config::ConfigNode& node, const std::string& base, config::Range range) {
  const std::string ms_key = base + "_ms";
  const std::string us_key = base + "_us";
  const bool has_ms = node.has(ms_key);
  const bool has_us = node.has(us_key);
  if (has_ms && has_us) {
    node.fail(us_key, fmt::format("only one of {} and {}", ms_key, us_key));
  }
  if (!has_ms && !has_us) {
    node.fail(ms_key, fmt::format("{} or {} ({})", ms_key, us_key, range.describe()));
  }
  return has_ms ? from_milliseconds(node.number(ms_key, range)) : from_microseconds(node.number(us_key, range));
}

}  // namespace

DistributionPtr make_fixed(Duration value) { return std::make_shared<Fixed>(value); }
DistributionPtr make_uniform(Duration min, Duration max) { return std::make_shared<Uniform>(min, max); }
DistributionPtr make_normal(Duration mean, Duration sd) { return std::make_shared<Normal>(mean, sd); }
DistributionPtr make_lognormal(Duration median, double sigma) { return std::make_shared<LogNormal>(median, sigma); }
DistributionPtr make_empirical(std::vector<Duration> samples) {
  return std::make_shared<Empirical>(std::move(samples));
}

const std::vector<std::string>& distribution_keys() {
  static const std::vector<std::string> keys = {
      "dist",    "value_ms", "value_us", "min_ms",    "min_us",    "max_ms", "max_us",     "mean_ms",
      "mean_us", "sd_ms",    "sd_us",    "median_ms", "median_us", "sigma",  "samples_ms", "samples_us"};
  return keys;
}

DistributionPtr parse_distribution(const config::ConfigNode& node, const std::vector<std::string>& extra_keys) {
  node.expect_map("a distribution map such as {dist: fixed, value_ms: 5}");
  std::vector<std::string> allowed = distribution_keys();
  allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
  node.expect_keys(allowed);
  const std::string kind = node.choice("dist", {"fixed", "uniform", "normal", "lognormal", "empirical"});
  const auto nonneg = config::Range::non_negative();
  if (kind == "fixed") {
    return make_fixed(read_time(node, "value", nonneg));
  }
  if (kind == "uniform") {
    const Duration lo = read_time(node, "min", nonneg);
    const Duration hi = read_time(node, "max", nonneg);
    if (hi < lo) {
      node.fail(node.has("max_ms") ? "max_ms" : "max_us", "a maximum not below the minimum");
    }
    return make_uniform(lo, hi);
  }
  if (kind == "normal") {
    return make_normal(read_time(node, "mean", nonneg), read_time(node, "sd", nonneg));
  }
  if (kind == "lognormal") {
    const Duration median = read_time(node, "median", config::Range::positive());
    return make_lognormal(median, node.number("sigma", config::Range::between(0.0, 5.0)));
  }
  const bool has_ms = node.has("samples_ms");
  const std::string key = has_ms ? "samples_ms" : "samples_us";
  const std::vector<double> values = node.numbers(key, nonneg);
  if (values.empty()) {
    node.fail(key, "at least one sample");
  }
  std::vector<Duration> samples;
  for (const double v : values) {
    samples.push_back(has_ms ? from_milliseconds(v) : from_microseconds(v));
  }
  return make_empirical(std::move(samples));
}

}  // namespace timerig::stats
