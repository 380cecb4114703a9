// Each coverage case over its few CI seeds: every quantity's 95 % intervals must cover the truth at
// a rate consistent with the 90-99 % band (the benchmark's many seeds give the table).

#include <catch2/catch.hpp>

#include "tests/coverage/coverage_case.hpp"
#include "tests/support/sanitized_build.hpp"

using namespace timerig::coverage;
namespace test = timerig::test;

TEST_CASE("every coverage case's intervals cover the truth as often as they claim", "[coverage]") {
  for (const CoverageCase& c : coverage_cases()) {
    DYNAMIC_SECTION(c.name) {
      Tally tally;
      // Under the sanitizers one seed: the verdict is a binomial test, valid (if weaker) at any count.
      for (int s = 1; s <= test::seeds_for_build(c.ci_seeds, 1); ++s) {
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
