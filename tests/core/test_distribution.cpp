#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "core/config/config_node.hpp"
#include "core/stats/distribution.hpp"
#include "core/stats/latency_histogram.hpp"

using namespace timerig;
using config::ConfigError;
using config::ConfigNode;

namespace {
stats::DistributionPtr parse(const std::string& yaml) {
  return stats::parse_distribution(ConfigNode::from_string(yaml, "dist.yaml"));
}
double sampled_quantile(const stats::Distribution& d, double p, std::uint64_t seed = 1) {
  sim::Rng rng(seed);
  stats::LatencyHistogram h;
  for (int i = 0; i < 100000; ++i) {
    h.add(d.sample(rng));
  }
  return h.quantile_ns(p);
}
}  // namespace

TEST_CASE("every YAML distribution form parses, in ms and in us") {
  CHECK(parse("{dist: fixed, value_ms: 5}")->mean_ns() == Approx(5e6));
  CHECK(parse("{dist: fixed, value_us: 250}")->mean_ns() == Approx(250e3));
  CHECK(parse("{dist: uniform, min_ms: 5, max_ms: 20}")->quantile_ns(0.5) == Approx(12.5e6));
  CHECK(parse("{dist: normal, mean_us: 800, sd_us: 50}")->quantile_ns(0.5) == Approx(800e3));
  CHECK(parse("{dist: lognormal, median_ms: 40, sigma: 0.3}")->quantile_ns(0.5) == Approx(40e6));
  CHECK(parse("{dist: empirical, samples_ms: [3, 1, 2, 4]}")->quantile_ns(0.5) == Approx(2e6));
}

TEST_CASE("analytic quantiles match the sampled ones") {
  for (const char* yaml : {"{dist: uniform, min_ms: 5, max_ms: 20}", "{dist: normal, mean_ms: 10, sd_ms: 2}",
                           "{dist: lognormal, median_ms: 40, sigma: 0.5}"}) {
    const auto d = parse(yaml);
    INFO(yaml);
    for (const double p : {0.5, 0.9, 0.99}) {
      CHECK(sampled_quantile(*d, p) == Approx(d->quantile_ns(p)).epsilon(0.02));
      CHECK(d->cdf(d->quantile_ns(p)) == Approx(p).epsilon(1e-6));
    }
  }
}

TEST_CASE("a normal latency is truncated at zero, never negative") {
  const auto d = stats::make_normal(milliseconds(1), milliseconds(2));
  sim::Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    REQUIRE(d->sample(rng).count() >= 0);
  }
  CHECK(d->cdf(-1.0) == 0.0);
  CHECK(d->quantile_ns(0.1) == 0.0);
}

TEST_CASE("malformed distributions name their key and what was expected") {
  auto message_of = [](const std::string& yaml) {
    try {
      parse(yaml);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(message_of("{dist: gamma, value_ms: 1}"), Catch::Contains("dist") && Catch::Contains("one of: fixed"));
  CHECK_THAT(message_of("{dist: fixed}"), Catch::Contains("value_ms or value_us"));
  CHECK_THAT(message_of("{dist: fixed, value_ms: 1, value_us: 3}"), Catch::Contains("only one of"));
  CHECK_THAT(message_of("{dist: uniform, min_ms: 9, max_ms: 2}"), Catch::Contains("not below the minimum"));
  CHECK_THAT(message_of("{dist: lognormal, median_ms: 0, sigma: 1}"),
             Catch::Contains("median_ms") && Catch::Contains("> 0"));
  CHECK_THAT(message_of("{dist: normal, mean_ms: 1, sd_ms: 1, sd_mss: 2}"), Catch::Contains("unknown key"));
  CHECK_THAT(message_of("{dist: empirical, samples_ms: []}"), Catch::Contains("at least one sample"));
  CHECK_THAT(message_of("{dist: fixed, value_ms: -1}"), Catch::Contains("got \"-1\"") && Catch::Contains(">= 0"));
}

TEST_CASE("a distribution writes itself back in its YAML form") {
  const auto d = parse("{dist: lognormal, median_ms: 40, sigma: 0.3}");
  const auto j = d->to_json();
  CHECK(j.at("dist") == "lognormal");
  CHECK(j.at("median_ms").get<double>() == Approx(40));
}
