// The sensor timing fits and the quantile intervals on observations built from a known model.

#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>

#include "core/sim/rng.hpp"
#include "procedures/camera_latency/led_detector.hpp"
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

/// A rolling shutter whose row r exposes over [r L, r L + E] after the stamp, seen by flashes of
/// width `w` at random times: each row collects `full` DN times the fraction of the flash inside its
/// window, plus its own noise (`row_noise`) and the error `dark` of the dark profile taken off every
/// frame; the band goes through find_band as a frame's profile does.
struct RollingSensor {
  double exposure = 540;
  double line = 25;
  double w = 200;
  double full = 100;
  double row_noise = 0.4;
  int rows = 200;
};

std::vector<FlashObservation> rolling_flashes(const RollingSensor& s, int n, const std::vector<double>& dark,
                                              sim::Rng& rng) {
  std::vector<FlashObservation> out;
  std::vector<float> profile(static_cast<std::size_t>(s.rows));
  while (static_cast<int>(out.size()) < n) {
    // The flash centred on the window of a row well inside the frame, at any phase against the rows.
    const double centre_row = rng.uniform(0.25 * s.rows, 0.75 * s.rows);
    const double rise = s.line * centre_row + s.exposure / 2 - s.w / 2;
    for (int r = 0; r < s.rows; ++r) {
      const double inside = std::max(0.0, std::min(rise + s.w, s.line * r + s.exposure) - std::max(rise, s.line * r));
      profile[static_cast<std::size_t>(r)] =
          static_cast<float>(s.full * inside / s.w + rng.normal(0, s.row_noise) - dark[static_cast<std::size_t>(r)]);
    }
    const auto band = find_band(profile, std::max(8 * s.row_noise, 1.5), std::max(3 * s.row_noise, 0.5));
    REQUIRE(band);
    FlashObservation o;
    o.tau_us = rise + s.w / 2;
    o.width_us = s.w;
    o.centroid_row = band->centroid;
    o.band_sum = band->sum;
    o.plateau = band->plateau;
    o.rows_first = band->rows_first;
    o.rows = band->rows;
    out.push_back(o);
  }
  return out;
}
}  // namespace

TEST_CASE("rolling fit: a fully lit row's light from the rows that held the whole flash") {
  // A flash 8 rows long against an exposure of 21.6: the top 0.8 row of each sloped edge passes the
  // band's 90 %-of-peak cut, and the median it feeds reads a fully lit row low.
  const RollingSensor s;
  sim::Rng rng(11);
  const auto obs = rolling_flashes(s, 3000, std::vector<double>(static_cast<std::size_t>(s.rows), 0.0), rng);
  const auto fit = fit_rolling(obs, 99.5);
  REQUIRE(fit);
  CHECK(fit->line_time_us.value == Approx(s.line).epsilon(1e-4));
  CHECK(std::abs(fit->exposure_us.value - s.exposure) < 3 * fit->exposure_us.sigma);
  CHECK(std::abs(fit->exposure_us.value - s.exposure) < 0.05);
  double plateau = 0.0;
  for (const auto& o : obs) {
    plateau += o.plateau / static_cast<double>(obs.size());
  }
  CHECK(s.full - plateau > 0.02);  // the bias the fit avoids: ~0.3 us of exposure, some 25 sigma here
}

TEST_CASE("rolling fit: the dark profile's error, shared by every flash, is in the exposure's sigma") {
  // Each run has its own dark profile error (0.3 DN a row, as 12 dark frames of 1 DN row noise
  // leave it), the same in all of its 60 flashes.
  const RollingSensor s{.row_noise = 0.05};
  constexpr double kDark = 0.3;
  constexpr int kRuns = 300;
  sim::Rng rng(12);
  double ss = 0.0;
  double with = 0.0;
  double without = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    std::vector<double> dark(static_cast<std::size_t>(s.rows));
    for (auto& d : dark) {
      d = rng.normal(0, kDark);
    }
    const auto obs = rolling_flashes(s, 60, dark, rng);
    const auto fit = fit_rolling(obs, 99.5, kDark);
    const auto blind = fit_rolling(obs, 99.5);
    REQUIRE(fit);
    REQUIRE(blind);
    ss += (fit->exposure_us.value - s.exposure) * (fit->exposure_us.value - s.exposure);
    with += fit->exposure_us.sigma * fit->exposure_us.sigma;
    without += blind->exposure_us.sigma * blind->exposure_us.sigma;
  }
  const double spread = std::sqrt(ss / kRuns);
  INFO("spread " << spread << " us, sigma " << std::sqrt(with / kRuns) << " (without the dark term "
                 << std::sqrt(without / kRuns) << ")");
  CHECK(std::sqrt(with / kRuns) / spread == Approx(1.0).margin(0.15));
  CHECK(std::sqrt(without / kRuns) / spread < 0.8);
}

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

TEST_CASE("global fit: a shared error that wanders cancels from the exposure only between flashes fired together") {
  // A global shutter over [1000, 4000] after the stamp, flashes of 200 us. Start and end straddles
  // alternate every 0.15 s for 12 s, as the phase sweep fires them; 8 more start straddles come 30 s
  // later (as random-phase flashes may). Every flash's reported time is off by the LED clock
  // model's error: a random walk stepping every 0.5 s (0.5 us a step), shared, never in the
  // flashes' own scatter. The difference of the two sets' means keeps the walk's move between the
  // sets' times; time-matched pairs do not.
  constexpr double kStart = 1000;
  constexpr double kExposure = 3000;
  constexpr double kWidth = 200;
  constexpr int kRuns = 300;
  int paired_covered = 0;
  int means_covered = 0;
  for (int run = 0; run < kRuns; ++run) {
    sim::Rng rng(1000 + static_cast<std::uint64_t>(run));
    std::vector<double> walk(100, 0.0);
    for (std::size_t k = 1; k < walk.size(); ++k) {
      walk[k] = walk[k - 1] + rng.normal(0, 0.5);
    }
    std::vector<FlashObservation> obs;
    std::vector<double> rises;
    const auto flash = [&](double rise, double time_s) {
      rises.push_back(rise);
      const double inside = std::max(0.0, std::min(rise + kWidth, kStart + kExposure) - std::max(rise, kStart));
      if (inside <= 0) {
        return;
      }
      FlashObservation o;
      o.time_us = time_s * 1e6;
      o.tau_us = rise + kWidth / 2 + walk[static_cast<std::size_t>(time_s / 0.5)];
      o.width_us = kWidth;
      o.light = 100.0 * inside / kWidth + rng.normal(0, 0.1);
      o.spans_region = true;
      o.shared_sigma_us = 2.0;
      obs.push_back(o);
    };
    for (int i = 0; i < 10; ++i) {
      flash(1200 + 250.0 * i, 0.07 * i);  // fully inside
    }
    for (int i = 0; i < 40; ++i) {
      flash(rng.uniform(750, 1050), 1.0 + 0.3 * i);
      flash(rng.uniform(3750, 4050), 1.15 + 0.3 * i);
    }
    for (int i = 0; i < 8; ++i) {
      flash(rng.uniform(820, 980), 42.0 + 0.3 * i);
    }
    const auto paired = fit_global(obs, FlashPhases{rises, 33333.0});
    for (auto& o : obs) {
      o.shared_sigma_us = 0;  // the same flashes as if their errors were each their own
    }
    const auto means = fit_global(obs, FlashPhases{rises, 33333.0});
    REQUIRE(paired);
    REQUIRE(means);
    REQUIRE(paired->start_edges > 20);
    REQUIRE(paired->end_edges > 5);
    paired_covered += std::abs(paired->exposure_us.value - kExposure) <= 1.96 * paired->exposure_us.sigma ? 1 : 0;
    means_covered += std::abs(means->exposure_us.value - kExposure) <= 1.96 * means->exposure_us.sigma ? 1 : 0;
  }
  const double paired_coverage = static_cast<double>(paired_covered) / kRuns;
  const double means_coverage = static_cast<double>(means_covered) / kRuns;
  CHECK(paired_coverage >= 0.9);
  CHECK(paired_coverage <= 0.99);
  CHECK(means_coverage < 0.8);  // the walk is there to be cancelled
}
