#include <catch2/catch.hpp>

#include <cmath>

#include "core/sim/oscillator.hpp"

using namespace timerig;
using namespace timerig::sim;

TEST_CASE("a drifting oscillator gains drift_ppm microseconds per second") {
  Oscillator osc({.offset_s = 12.5, .drift_ppm = 20.0}, Rng(1));
  const SimTime t0{};
  const SimTime t60 = t0 + seconds(60);
  CHECK(osc.local_ns(t0) == 12'500'000'000);
  // 20 ppm = 1.2 ms per minute.
  CHECK(osc.local_ns(t60) - osc.local_ns(t0) == 60'000'000'000 + 1'200'000);
  CHECK(osc.rate_at(t60) == Approx(20e-6));
}

TEST_CASE("local time inverts to true time to the nanosecond") {
  Oscillator osc({.offset_s = -3.0, .drift_ppm = -47.0, .random_walk_ppm = 0.05}, Rng(7));
  for (std::int64_t s : {0, 1, 17, 600, 3599}) {
    const SimTime t = SimTime{} + seconds(s) + microseconds(123);
    CHECK(std::llabs((osc.true_time(osc.local_ns(t)) - t).count()) <= 1);
  }
}

TEST_CASE("random-walk frequency noise is seeded and grows like a random walk") {
  const OscillatorParams p{.offset_s = 0, .drift_ppm = 0, .random_walk_ppm = 0.1};
  Oscillator a(p, Rng(99));
  Oscillator b(p, Rng(99));
  Oscillator c(p, Rng(100));
  const SimTime t = SimTime{} + seconds(1000);
  CHECK(a.local_ns(t) == b.local_ns(t));
  CHECK(a.local_ns(t) != c.local_ns(t));

  // Across many seeds the frequency after T seconds has sd = rw * sqrt(T) (1e-7 * sqrt(400) = 2 ppm).
  double sum_sq = 0;
  constexpr int kSeeds = 400;
  for (int seed = 0; seed < kSeeds; ++seed) {
    Oscillator o(p, Rng(static_cast<std::uint64_t>(seed)));
    const double f = o.rate_at(SimTime{} + seconds(400));
    sum_sq += f * f;
  }
  const double sd_ppm = std::sqrt(sum_sq / kSeeds) * 1e6;
  CHECK(sd_ppm == Approx(2.0).epsilon(0.12));
}

TEST_CASE("an oscillator without noise is exactly affine, with offset_ns_at as truth") {
  Oscillator osc({.offset_s = 1.0, .drift_ppm = 50.0}, Rng(3));
  const SimTime t = SimTime{} + seconds(100);
  CHECK(osc.offset_ns_at(t) == Approx(1e9 + 50e-6 * 100e9));
}
