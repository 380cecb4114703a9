#include <catch2/catch.hpp>

#include "core/errors.hpp"
#include "core/sim/rng.hpp"
#include "procedures/pps/pulse_train.hpp"

using namespace timerig;
using namespace timerig::pps;

TEST_CASE("the pulse-rate guard counts missed and spurious pulses and keeps them out of the fit") {
  // 20 pulses of an exact 1 s + 10 µs period (10 ppm fast observer), pulse 7 missing, a spurious
  // edge 0.4 s after pulse 12, and a spurious edge before the first real pulse.
  std::vector<std::int64_t> stamps = {500000000 - 300000000};
  for (std::int64_t k = 0; k < 20; ++k) {
    if (k == 7) {
      continue;
    }
    stamps.push_back(500000000 + k * 1000010000);
    if (k == 12) {
      stamps.push_back(500000000 + k * 1000010000 + 400000000);
    }
  }
  const auto r = analyse_pulse_train(stamps, PulseGuard{}, {1, 2, 5});
  CHECK(r.pulses.size() == 19);
  CHECK(r.missed == 1);
  CHECK(r.spurious == 2);
  CHECK(r.pulses.back().index == 19);
  // Exact data: if a spurious edge had been averaged in, the period and residuals would show it.
  CHECK(r.period_ns == Approx(1000010000.0).margin(1e-3));
  CHECK(r.frequency_offset_ppm == Approx(10.0).margin(1e-6));
  CHECK(r.jitter_rms_ns < 1e-3);
  REQUIRE(r.adev.size() == 3);
  CHECK(r.adev[0].adev < 1e-15);  // a pure frequency offset has zero Allan deviation
}

TEST_CASE("a train too short for a fit is bad input") {
  CHECK_THROWS_AS(analyse_pulse_train({0, 1000000000}, PulseGuard{}, {1}), BadInput);
}

TEST_CASE("Allan deviation of white phase noise is sqrt(3) sigma / tau") {
  sim::Rng rng(3);
  std::vector<std::optional<double>> phase;
  for (int i = 0; i < 20000; ++i) {
    phase.emplace_back(rng.normal(0.0, 100e-9));
  }
  phase[500].reset();  // a gap costs its terms, not the estimate
  const auto a1 = overlapping_adev(phase, 1.0, 1);
  const auto a10 = overlapping_adev(phase, 1.0, 10);
  CHECK(a1.adev == Approx(std::sqrt(3.0) * 100e-9).epsilon(0.03));
  CHECK(a10.adev == Approx(std::sqrt(3.0) * 100e-9 / 10).epsilon(0.05));
  CHECK(a1.terms == 20000 - 2 - 3);
}

TEST_CASE("Allan deviation of random-walk frequency noise grows as sqrt(tau)") {
  // An oscillator whose frequency takes a random step of sigma_w each second (what the mock rig's
  // random_walk_ppm models): sigma_y^2(tau) = sigma_w^2 (2 tau^2 + 1) / (6 tau) for tau in seconds.
  sim::Rng rng(9);
  constexpr double kStep = 1e-9;
  std::vector<std::optional<double>> phase;
  double y = 0.0;
  double x = 0.0;
  for (int i = 0; i < 200000; ++i) {
    phase.emplace_back(x);
    y += rng.normal(0.0, kStep);
    x += y;
  }
  for (const std::size_t m : {1u, 10u, 100u}) {
    const double tau = static_cast<double>(m);
    const double truth = kStep * std::sqrt((2 * tau * tau + 1) / (6 * tau));
    CAPTURE(m);
    CHECK(overlapping_adev(phase, 1.0, m).adev == Approx(truth).epsilon(m == 100 ? 0.25 : 0.1));
  }
}
