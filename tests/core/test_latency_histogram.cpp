#include <catch2/catch.hpp>

#include <vector>

#include <nlohmann/json.hpp>

#include "core/sim/rng.hpp"
#include "core/stats/latency_histogram.hpp"

using namespace timerig;
using timerig::stats::LatencyHistogram;

TEST_CASE("histogram quantiles stay within 0.2 % of the exact sample quantiles") {
  sim::Rng rng(5);
  LatencyHistogram h;
  std::vector<double> values;
  for (int i = 0; i < 20000; ++i) {
    const double v = 50e6 * std::exp(rng.normal(0, 0.4));  // ~50 ms lognormal, in ns
    values.push_back(std::round(v));
    h.add_ns(static_cast<std::int64_t>(std::round(v)));
  }
  for (const double p : {0.5, 0.9, 0.99, 0.999}) {
    const double exact = stats::sample_quantile(values, p);
    CHECK(h.quantile_ns(p) == Approx(exact).epsilon(0.002));
  }
  CHECK(h.count() == 20000);
  CHECK(static_cast<double>(h.max_ns()) == *std::max_element(values.begin(), values.end()));
}

TEST_CASE("small values are exact and merging equals adding") {
  LatencyHistogram a;
  LatencyHistogram b;
  LatencyHistogram all;
  for (int i = 0; i < 1000; ++i) {
    (i % 2 ? a : b).add_ns(i);
    all.add_ns(i);
  }
  a.merge(b);
  CHECK(a.count() == all.count());
  CHECK(a.quantile_ns(0.5) == all.quantile_ns(0.5));
  CHECK(a.mean_ns() == Approx(499.5));
  CHECK(a.min_ns() == 0);
  CHECK(a.max_ns() == 999);
}

TEST_CASE("memory stays bounded however many samples stream in") {
  LatencyHistogram h;
  sim::Rng rng(9);
  for (int i = 0; i < 200000; ++i) {
    h.add_ns(static_cast<std::int64_t>(rng.uniform(0, 1e9)));  // up to 1 s
  }
  // 1 s needs 2^30 ns: about 20 octaves of 512 buckets, regardless of the sample count.
  CHECK(h.memory_buckets() < 22 * 512);
  const auto j = h.summary_json(1e6);
  CHECK(j.at("n") == 200000);
  CHECK(j.at("p50").get<double>() == Approx(500).epsilon(0.01));
}
