// Each coverage case over its few CI seeds: every quantity's 95 % intervals must cover the truth at
// a rate consistent with the 90-99 % band (the benchmark's many seeds give the table).

#include <catch2/catch.hpp>

#include "tests/coverage/coverage_case.hpp"

using namespace timerig::coverage;

TEST_CASE("every coverage case's intervals cover the truth as often as they claim", "[coverage]") {
  for (const CoverageCase& c : coverage_cases()) {
    DYNAMIC_SECTION(c.name) {
      Tally tally;
      for (int s = 1; s <= c.ci_seeds; ++s) {
        c.run(static_cast<std::uint64_t>(s), tally);
      }
      INFO(tally.table());
      REQUIRE(!tally.rows().empty());
      for (const Row& r : tally.rows()) {
        CHECK(judge(r) == Verdict::in_band);
      }
    }
  }
}
