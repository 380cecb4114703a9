#include <catch2/catch.hpp>

#include "rig/sync/delay_filter.hpp"

using namespace timerig;
using namespace timerig::rig;

namespace {
Duration us(std::int64_t v) { return microseconds(v); }
}  // namespace

TEST_CASE("the delay filter tracks the minimum RTT and the median excess above it") {
  DelayFilter f({.window = 8, .max_dev_ratio = 10, .min_gate = us(50), .warmup = 4});
  for (const std::int64_t rtt : {1300, 1100, 1500, 1200, 1000, 1400, 1600, 1250}) {
    f.observe(us(rtt));
  }
  CHECK(f.min_rtt() == us(1000));
  // Sorted excess: 0 100 200 250 300 400 500 600; the upper median is 300.
  CHECK(f.median_excess_ns() == Approx(300e3));
  CHECK(f.gate_ns() == Approx(3000e3));
  CHECK(f.min_gap_ns() > 0);
  CHECK(f.excess_ns(us(1000)) == Approx(f.min_gap_ns()));
}

TEST_CASE("the delay test rejects spikes only once warmed up") {
  DelayFilter f({.window = 16, .max_dev_ratio = 10, .min_gate = us(50), .warmup = 4});
  f.observe(us(1000));
  CHECK(f.accepts(us(40000)));  // nothing to judge against yet
  for (const std::int64_t rtt : {1100, 1200, 1050, 1150}) {
    f.observe(us(rtt));
  }
  CHECK(f.accepts(us(1800)));
  CHECK_FALSE(f.accepts(us(20000)));
}

TEST_CASE("a lasting rise of the base latency is followed once the window has turned over") {
  DelayFilter f({.window = 16, .max_dev_ratio = 10, .min_gate = us(50), .warmup = 4});
  for (int i = 0; i < 16; ++i) {
    f.observe(us(1000 + 10 * (i % 5)));
  }
  CHECK_FALSE(f.accepts(us(9000)));
  for (int i = 0; i < 16; ++i) {
    f.observe(us(9000 + 10 * (i % 5)));
  }
  CHECK(f.min_rtt() == us(9000));
  CHECK(f.accepts(us(9020)));
}
