#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "core/sim/rng.hpp"
#include "procedures/pps/correlated_mean.hpp"

using namespace timerig;

namespace {
/// An AR(1) series x[k] = phi x[k-1] + e[k]: integrated autocorrelation time (1 + phi) / (1 - phi).
std::vector<double> ar1(double phi, std::size_t n, std::uint64_t seed, double mean = 0) {
  sim::Rng rng(seed);
  std::vector<double> x(n);
  double v = rng.normal(0, 1 / std::sqrt(1 - phi * phi));
  for (auto& xi : x) {
    v = phi * v + rng.normal(0, 1);
    xi = mean + v;
  }
  return x;
}
}  // namespace

TEST_CASE("independent samples: tau near 1, sigma the standard error") {
  const auto x = ar1(0.0, 4000, 1, 5.0);
  const auto m = pps::correlated_mean(x);
  CHECK(m.mean == Approx(5.0).margin(0.1));
  CHECK(m.tau == Approx(1.0).margin(0.3));
  CHECK(m.sigma == Approx(1.0 / std::sqrt(4000.0)).epsilon(0.2));
}

TEST_CASE("a correlated series: tau from its autocorrelation, and its 95 % intervals hold 95 % of the time") {
  const double phi = 0.95;  // tau = 39 samples
  int covered = 0;
  const int trials = 400;
  double tau_sum = 0;
  for (int s = 1; s <= trials; ++s) {
    const auto m = pps::correlated_mean(ar1(phi, 600, static_cast<std::uint64_t>(s)));
    covered += std::abs(m.mean) <= 1.96 * m.sigma ? 1 : 0;
    tau_sum += m.tau;
  }
  CHECK(tau_sum / trials == Approx((1 + phi) / (1 - phi)).epsilon(0.35));
  // A fixed "one independent sample per 60" would give the right answer only by luck; so would
  // ignoring the correlation (about 25 % coverage here).
  CHECK(static_cast<double>(covered) / trials > 0.90);
  CHECK(static_cast<double>(covered) / trials < 0.99);
}
