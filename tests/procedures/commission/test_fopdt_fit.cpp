#include <catch2/catch.hpp>

#include "core/errors.hpp"
#include "procedures/commission/fopdt_fit.hpp"
#include "procedures/commission/rpm_series.hpp"
#include "tests/procedures/commission/synthetic_steps.hpp"
#include "tests/support/sanitized_build.hpp"

using namespace timerig;
using namespace timerig::procedures::commission;
using namespace timerig::test;

TEST_CASE("fopdt fit: noise-free point samples give the exact constants") {
  sim::Rng rng(1);
  const SyntheticActuator a{0.025, 0.060, 0.008};
  const auto steps = telemetry_steps(a, {.rate_hz = 1000, .hold = 1, .delay = 0, .noise = 0}, 2, 0.6, rng);
  const auto fit = fit_fopdt(steps);
  CHECK(fit.converged);
  // Whole-rpm rounding of the samples is the only error left.
  CHECK(fit.tau_up.value == Approx(a.tau_up).epsilon(2e-3));
  CHECK(fit.tau_down.value == Approx(a.tau_down).epsilon(2e-3));
  CHECK(fit.dead_time.value == Approx(a.dead_time).margin(5e-5));
  CHECK(fit.residual_rms < 0.5);
}

TEST_CASE("fopdt fit: interval means (tachometer revolutions) give the exact constants") {
  sim::Rng rng(2);
  const SyntheticActuator a{0.012, 0.140, 0.0};
  const auto fit = fit_fopdt(tachometer_steps(a, 2, 1.0, 0.0, rng));
  CHECK(fit.tau_up.value == Approx(a.tau_up).epsilon(2e-3));
  CHECK(fit.tau_down.value == Approx(a.tau_down).epsilon(2e-3));
  CHECK(fit.dead_time.value == Approx(0.0).margin(1e-4));
}

TEST_CASE("fopdt fit: held, late, noisy telemetry: tau unbiased, dead time carries the delivery delay") {
  // The 95 % intervals must cover the truth in at least 90 % of seeded runs.
  const SyntheticActuator a{0.032, 0.055, 0.006};
  const TelemetryShape tel{.rate_hz = 200, .hold = 3, .delay = 0.004, .noise = 40};
  int covered = 0;
  int total = 0;
  const int seeds = timerig::test::seeds_for_build(60, 6);
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    sim::Rng rng(seed);
    const auto fit = fit_fopdt(telemetry_steps(a, tel, 3, 0.6, rng));
    CHECK(std::abs(fit.tau_up.value / a.tau_up - 1) < 0.05);
    CHECK(std::abs(fit.dead_time.value - (a.dead_time + tel.delay)) < 0.001);
    // Ground truth of what telemetry can see: the motor's dead time plus the message delay.
    covered +=
        (fit.tau_up.ci95_low() <= a.tau_up && a.tau_up <= fit.tau_up.ci95_high()) +
        (fit.tau_down.ci95_low() <= a.tau_down && a.tau_down <= fit.tau_down.ci95_high()) +
        (fit.dead_time.ci95_low() <= a.dead_time + tel.delay && a.dead_time + tel.delay <= fit.dead_time.ci95_high());
    total += 3;
  }
  WARN(covered << " of " << total << " intervals cover the truth");
  if (!timerig::test::kSanitizedBuild) {  // coverage over 6 seeds says little; the normal build checks 60
    CHECK(covered >= 0.9 * total);
  }
}

TEST_CASE("fopdt fit: the initial guess is close and the naive rise time folds dead time into tau") {
  sim::Rng rng(5);
  const SyntheticActuator a{0.030, 0.080, 0.015};
  const auto steps = telemetry_steps(a, {.rate_hz = 500, .hold = 1, .delay = 0, .noise = 20}, 3, 0.8, rng);
  const auto g = initial_guess(steps);
  CHECK(g.tau_up == Approx(a.tau_up).epsilon(0.3));
  CHECK(g.dead_time == Approx(a.dead_time).margin(0.005));
  const auto naive = naive_rise_time(steps);
  CHECK(naive.tau_up == Approx(a.tau_up + a.dead_time).margin(0.004));
  CHECK(naive.tau_down == Approx(a.tau_down + a.dead_time).margin(0.004));
}

TEST_CASE("fopdt fit: refuses data without a step in each direction") {
  sim::Rng rng(6);
  auto steps = telemetry_steps({}, {}, 2, 0.5, rng);
  steps.erase(std::remove_if(steps.begin(), steps.end(), [](const StepData& s) { return !s.up; }), steps.end());
  CHECK_THROWS_AS(fit_fopdt(steps), BadInput);
}

TEST_CASE("rpm series: first of each hold, revolutions from edges, and step windows") {
  const auto t = [](double s) { return HostTime::from_ns(static_cast<std::int64_t>(s * 1e9)); };
  const auto held =
      first_of_each_hold({{t(0.00), 100}, {t(0.01), 100}, {t(0.02), 100}, {t(0.03), 130}, {t(0.04), 130}});
  REQUIRE(held.size() == 2);
  CHECK(held[1].t == t(0.03));
  // Two blades: every second edge closes a revolution, and the next starts at the edge after it, so
  // that no two revolutions share an edge (and its timing error); a long gap restarts the count.
  const auto revs = revolutions_from_edges(
      {t(0.000), t(0.005), t(0.010), t(0.015), t(0.020), t(0.025), t(0.030), t(1.0), t(1.01), t(1.02)}, 2,
      milliseconds(100));
  REQUIRE(revs.size() == 3);
  CHECK(revs[0].rpm == Approx(6000));
  CHECK(revs[1].a == t(0.015));
  CHECK(revs[1].b == t(0.025));
  CHECK(revs[2].a == t(1.0));
  CHECK(revs[2].rpm == Approx(3000));
  const auto st = cut_step(revs, t(0.0), t(-0.1), t(0.5), true);
  CHECK(st.samples.size() == 2);
  CHECK(st.samples[1].t_a == Approx(0.015));
}
