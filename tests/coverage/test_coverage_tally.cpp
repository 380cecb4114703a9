#include <catch2/catch.hpp>

#include "tests/coverage/coverage_tally.hpp"

using namespace timerig::coverage;

TEST_CASE("binomial cdf matches small cases worked by hand", "[coverage]") {
  CHECK(binomial_cdf(0, 2, 0.5) == Approx(0.25));
  CHECK(binomial_cdf(1, 2, 0.5) == Approx(0.75));
  CHECK(binomial_cdf(2, 2, 0.5) == 1.0);
  CHECK(binomial_cdf(3, 10, 0.9) == Approx(9.1216e-6).epsilon(1e-3));
}

TEST_CASE("a sigma row counts a trial covered within 1.96 sigma", "[coverage]") {
  Tally t;
  t.add_sigma("x", 10.0, 1.0, 11.9);  // z 1.9: covered
  t.add_sigma("x", 10.0, 1.0, 12.1);  // z 2.1: not
  t.add_sigma("x", 10.0, 0.0, 10.5);  // no sigma: never covered
  const Row* r = t.find("x");
  REQUIRE(r != nullptr);
  CHECK(r->trials == 3);
  CHECK(r->covered == 1);
  CHECK(std::isinf(r->worst_abs_z));
}

TEST_CASE("an interval row with an unbounded side covers what lies beyond its finite bound", "[coverage]") {
  Tally t;
  t.add_interval("q", 1.0, std::numeric_limits<double>::infinity(), 1e9);
  t.add_interval("q", 1.0, 2.0, 0.5);
  CHECK(t.find("q")->covered == 1);
}

TEST_CASE("the verdict needs evidence: narrow and wide rows are caught, small honest runs pass", "[coverage]") {
  CHECK(judge(Row{"a", 40, 38, 0}) == Verdict::in_band);
  CHECK(judge(Row{"b", 40, 40, 0}) == Verdict::in_band);  // 40 of 40 is plausible at 99 %
  CHECK(judge(Row{"c", 40, 25, 0}) == Verdict::too_narrow);
  CHECK(judge(Row{"d", 2000, 2000, 0}) == Verdict::too_wide);
  CHECK(judge(Row{"e", 2000, 1900, 0}) == Verdict::in_band);
}

TEST_CASE("merged tallies add their trials", "[coverage]") {
  Tally a;
  Tally b;
  a.add_sigma("x", 0, 1, 0);
  b.add_sigma("x", 0, 1, 5);
  b.add_sigma("y", 0, 1, 0);
  a.merge(b);
  CHECK(a.find("x")->trials == 2);
  CHECK(a.find("x")->covered == 1);
  CHECK(a.find("y")->trials == 1);
  CHECK(a.table().find("TOO") == std::string::npos);
}

TEST_CASE("a hard bound row holds only when every trial is inside its bound, however many trials") {
  Tally t;
  for (int i = 0; i < 5000; ++i) {
    t.add_hard_bound("bound", 0.0, 10.0, 9.0);
  }
  CHECK(judge(*t.find("bound")) == Verdict::in_band);  // 100 % is what a bound claims, not too wide
  t.add_hard_bound("bound", 0.0, 10.0, 10.5);
  CHECK(judge(*t.find("bound")) == Verdict::too_narrow);
  CHECK(t.table().find("BOUND BROKEN") != std::string::npos);
}
