#pragma once
// A coverage case runs one procedure on a simulated bench whose truths it draws from wide ranges
// under `seed`, and adds one trial per published quantity to the tally. Cases are listed once, in
// coverage_cases.cpp; the ctest suite runs each over a few seeds, `bench_coverage` over many.

#include <cstdint>
#include <string>
#include <vector>

#include "tests/coverage/coverage_tally.hpp"

namespace timerig::coverage {

struct CoverageCase {
  std::string name;  ///< the procedure and variant, e.g. "clock_sync" or "camera_latency/rig_led"
  void (*run)(std::uint64_t seed, Tally& tally);
  int ci_seeds;  ///< seeds the ctest suite runs (the benchmark runs more)
};

/// Every case, in the order the table prints them.
const std::vector<CoverageCase>& coverage_cases();

}  // namespace timerig::coverage
