#include <catch2/catch.hpp>

#include "core/sim/rng.hpp"
#include "procedures/conditions/mann_kendall.hpp"

using namespace timerig;
using namespace timerig::conditions;

TEST_CASE("Mann-Kendall finds a monotonic trend and its Sen slope") {
  std::vector<double> rising;
  auto rng = sim::Rng::stream(5, "mk");
  for (int i = 0; i < 30; ++i) {
    rising.push_back(100.0 + 0.5 * i + rng.normal(0, 1.0));
  }
  const auto t = mann_kendall(rising);
  CHECK(t.s > 0);
  CHECK(t.p_value < 1e-6);
  CHECK(t.sen_slope == Approx(0.5).margin(0.1));

  std::vector<double> strictly;
  for (int i = 0; i < 10; ++i) {
    strictly.push_back(i);
  }
  const auto s = mann_kendall(strictly);
  CHECK(s.s == 45);                                 // every pair rises
  CHECK(s.variance == Approx(10 * 9 * 25 / 18.0));  // n(n-1)(2n+5)/18
  CHECK(s.z == Approx(44 / std::sqrt(125.0)));
}

TEST_CASE("Mann-Kendall sees no trend in noise and corrects for ties") {
  auto rng = sim::Rng::stream(6, "mk-noise");
  int significant = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> noise;
    for (int i = 0; i < 40; ++i) {
      noise.push_back(rng.normal(10, 2));
    }
    significant += mann_kendall(noise).p_value < 0.01 ? 1 : 0;
  }
  CHECK(significant <= 6);  // about 1 % false alarms at alpha 0.01

  const auto tied = mann_kendall({1, 1, 1, 1, 2, 2, 2, 2});
  CHECK(tied.s == 16);
  // Ties shrink the variance: groups of 4 and 4 remove 2 * 4*3*13 from n(n-1)(2n+5) = 1176.
  CHECK(tied.variance == Approx((1176.0 - 2 * 156.0) / 18.0));
  CHECK(mann_kendall({1, 2, 3}).p_value == 1.0);  // too short to say
}
