#include "reports/quantile_distribution.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::reports {

std::optional<double> quantile_of_tag(const std::string& tag) {
  if (tag.size() < 2 || tag[0] != 'p' || !std::all_of(tag.begin() + 1, tag.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c)) != 0;
      })) {
    return std::nullopt;
  }
  const std::string digits = tag.substr(1);
  if (digits.size() > 6) {
    return std::nullopt;
  }
  // One digit is a percentage (p5 = 5 %); more are the digits after the decimal point (p999 = 0.999).
  const double scale = digits.size() == 1 ? 100.0 : std::pow(10.0, static_cast<double>(digits.size()));
  const double p = std::stod(digits) / scale;
  if (p <= 0.0 || p >= 1.0) {
    return std::nullopt;
  }
  return p;
}

stats::DistributionPtr distribution_through_quantiles(std::vector<QuantileKnot> knots, std::size_t samples) {
  std::sort(knots.begin(), knots.end(), [](const QuantileKnot& a, const QuantileKnot& b) { return a.p < b.p; });
  knots.erase(
      std::unique(knots.begin(), knots.end(), [](const QuantileKnot& a, const QuantileKnot& b) { return a.p == b.p; }),
      knots.end());
  if (knots.size() < 2) {
    throw BadInput(
        fmt::format("{} quantile(s) of distinct probability; a distribution needs at least two", knots.size()));
  }
  for (std::size_t i = 1; i < knots.size(); ++i) {
    if (knots[i].x_ns < knots[i - 1].x_ns) {
      throw BadInput(fmt::format("the quantiles decrease: p{} = {} ns is below p{} = {} ns", knots[i].p, knots[i].x_ns,
                                 knots[i - 1].p, knots[i - 1].x_ns));
    }
  }
  // The tails: mirror the first segment's spread down to p = 0, extend the last segment's slope to p = 1.
  const auto& a = knots[0];
  const auto& b = knots[1];
  const double low_slope = (b.x_ns - a.x_ns) / (b.p - a.p);
  knots.insert(knots.begin(), QuantileKnot{0.0, std::max(0.0, a.x_ns - low_slope * a.p)});
  const auto& y = knots[knots.size() - 2];
  const auto& z = knots.back();
  const double high_slope = (z.x_ns - y.x_ns) / (z.p - y.p);
  knots.push_back(QuantileKnot{1.0, z.x_ns + high_slope * (1.0 - z.p)});

  std::vector<Duration> values;
  values.reserve(samples);
  std::size_t k = 1;
  for (std::size_t i = 0; i < samples; ++i) {
    // Sample i stands for probabilities ((i), (i + 1)] / n: the empirical quantile at p = (i + 1) / n is
    // this value, so a stored quantile whose p is a multiple of 1/n is reproduced exactly.
    const double p = static_cast<double>(i + 1) / static_cast<double>(samples);
    while (k + 1 < knots.size() && knots[k].p < p) {
      ++k;
    }
    const auto& lo = knots[k - 1];
    const auto& hi = knots[k];
    const double f = hi.p > lo.p ? (p - lo.p) / (hi.p - lo.p) : 0.0;
    values.push_back(Duration{static_cast<std::int64_t>(std::llround(lo.x_ns + f * (hi.x_ns - lo.x_ns)))});
  }
  return stats::make_empirical(std::move(values));
}

}  // namespace timerig::reports
