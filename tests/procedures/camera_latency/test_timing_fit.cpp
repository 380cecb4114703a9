// The sensor timing fits and the quantile intervals on observations built from a known model.

#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>

#include "core/sim/rng.hpp"
#include "procedures/camera_latency/quantile_interval.hpp"
#include "procedures/camera_latency/timing_fit.hpp"

using namespace timerig;
using namespace timerig::procedures::camera_latency;

namespace {
std::vector<double> sorted_uniform(std::size_t n, std::uint64_t seed) {
  sim::Rng rng(seed);
  std::vector<double> v(n);
  for (auto& x : v) {
    x = rng.uniform(0, 1000);
  }
  std::sort(v.begin(), v.end());
  return v;
}

/// A global shutter exposing [start, start + exposure] after the stamp, seen by flashes of width
/// `w` rising at `rises`: each collects the fraction of its width inside the window.
std::vector<FlashObservation> global_flashes(const std::vector<double>& rises, double start, double exposure, double w,
                                             double shared_sigma) {
  std::vector<FlashObservation> out;
  for (const double r : rises) {
    const double inside = std::max(0.0, std::min(r + w, start + exposure) - std::max(r, start));
    if (inside <= 0) {
      continue;  // a dark frame: no observation
    }
    FlashObservation o;
    o.tau_us = r + w / 2;
    o.width_us = w;
    o.light = 100.0 * inside / w;
    o.spans_region = true;
    o.shared_sigma_us = shared_sigma;
    out.push_back(o);
  }
  return out;
}
}  // namespace

TEST_CASE("quantile interval: the order statistics the binomial distribution puts 2.5 % beyond each side") {
  const auto v = sorted_uniform(100, 1);
  const auto median = quantile_interval(v, 0.5);
  // The textbook 95 % interval of the median of 100 values: X(40) and X(61).
  REQUIRE(median.low);
  REQUIRE(median.high);
  CHECK(*median.low == v[39]);
  CHECK(*median.high == v[60]);
  CHECK(median.sigma().value() == Approx((v[60] - v[39]) / 3.919928));
  CHECK(median.unbounded_reason.empty());
}

TEST_CASE("quantile interval: a rank past the sample leaves that side unbounded, never the sample maximum") {
  const auto small = quantile_interval(sorted_uniform(1000, 2), 0.999);
  CHECK(small.low.has_value());
  CHECK_FALSE(small.high.has_value());
  CHECK_FALSE(small.sigma().has_value());
  CHECK_THAT(small.unbounded_reason, Catch::Contains("from above"));
  const auto large = quantile_interval(sorted_uniform(20000, 3), 0.999);
  CHECK(large.high.has_value());
  CHECK(large.unbounded_reason.empty());
  const auto tiny = quantile_interval(sorted_uniform(3, 4), 0.5);
  CHECK_FALSE(tiny.low.has_value());
  CHECK_FALSE(tiny.high.has_value());
  CHECK_THAT(tiny.unbounded_reason, Catch::Contains("either side"));
}

TEST_CASE("quantile interval: covers the population quantile about 95 % of the time") {
  int covered = 0;
  constexpr int kRuns = 400;
  for (int s = 0; s < kRuns; ++s) {
    const auto q = quantile_interval(sorted_uniform(500, 100 + s), 0.9);  // the truth is 900
    covered += (*q.low <= 900.0 && 900.0 <= *q.high) ? 1 : 0;
  }
  CHECK(covered >= 0.92 * kRuns);
  CHECK(covered <= 0.985 * kRuns);
}

TEST_CASE("quantile interval widened by a shift every value shares") {
  const auto v = sorted_uniform(100, 5);
  const auto q = quantile_interval(v, 0.5);
  const auto w = widen(q, 10.0);
  CHECK(q.value - *w.low == Approx(std::hypot(q.value - *q.low, 1.959964 * 10.0)));
  CHECK(*w.high - q.value == Approx(std::hypot(*q.high - q.value, 1.959964 * 10.0)));
}

TEST_CASE("global fit: an edge no flash straddled lies between the fired phases around it") {
  // Full flashes rise at 1200 ... 3600; the flash fired before them rose at 700 (dark: it ended at
  // 900, before the exposure began at 1000), the one after at 4100 (dark: after the end at 4000).
  // The start edge is somewhere in [900, 1200], the end in [3800, 4100].
  const std::vector<double> rises = {700, 1200, 1500, 2500, 3600, 4100};
  const auto obs = global_flashes(rises, 1000, 3000, 200, 0.0);
  const auto fit = fit_global(obs, FlashPhases{rises, 33333.0});
  REQUIRE(fit);
  CHECK(fit->start_edges == 0);
  CHECK(fit->end_edges == 0);
  CHECK(fit->start_us.value == Approx(1050.0));
  CHECK(fit->start_us.sigma == Approx(300.0 / std::sqrt(12.0)));
  CHECK(fit->exposure_us.value == Approx(3950.0 - 1050.0));
  CHECK(fit->exposure_us.sigma == Approx(std::sqrt(2.0) * 300.0 / std::sqrt(12.0)));
}

TEST_CASE("timing fits: the flashes' shared error goes once into the stamp offset and cancels from differences") {
  std::vector<double> rises;
  for (int i = 0; i < 40; ++i) {
    rises.push_back(700 + 20.0 * i);   // across the start edge at 1000
    rises.push_back(3700 + 20.0 * i);  // across the end edge at 4000
  }
  const auto plain = fit_global(global_flashes(rises, 1000, 3000, 200, 0.0), {rises, 33333.0});
  const auto shared = fit_global(global_flashes(rises, 1000, 3000, 200, 25.0), {rises, 33333.0});
  REQUIRE(plain);
  REQUIRE(shared);
  CHECK(plain->stamp_to_measure_us.value == Approx(2500.0).margin(0.5));
  CHECK(plain->exposure_us.value == Approx(3000.0).margin(0.5));
  CHECK(shared->stamp_to_measure_us.sigma == Approx(std::hypot(plain->stamp_to_measure_us.sigma, 25.0)));
  CHECK(shared->exposure_us.sigma == Approx(plain->exposure_us.sigma));

  // Rolling: tau = 2000 + 30 * centroid row, a band of 60 rows, 8 flashes per row of phase.
  std::vector<FlashObservation> bands;
  sim::Rng rng(7);
  for (int i = 0; i < 60; ++i) {
    FlashObservation o;
    o.centroid_row = 100 + 4.0 * i;
    o.tau_us = 2000 + 30.0 * o.centroid_row + rng.normal(0, 3);
    o.width_us = 200;
    o.plateau = 50;
    o.band_sum = 50 * 60;
    o.shared_sigma_us = 25.0;
    bands.push_back(o);
  }
  auto unshared = bands;
  for (auto& o : unshared) {
    o.shared_sigma_us = 0;
  }
  const auto with = fit_rolling(bands, 239.5);
  const auto without = fit_rolling(unshared, 239.5);
  REQUIRE(with);
  REQUIRE(without);
  CHECK(with->stamp_to_measure_us.sigma == Approx(std::hypot(without->stamp_to_measure_us.sigma, 25.0)));
  CHECK(with->line_time_us.sigma == Approx(without->line_time_us.sigma));
  CHECK(with->exposure_us.sigma == Approx(without->exposure_us.sigma));
}
