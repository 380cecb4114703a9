// Coverage table of every published uncertainty: each case over many seeds (default 200, or the
// first argument; a second argument keeps only the cases whose name contains it; a third is the first seed, default
// 1, so that a fresh range of seeds can check a change tuned on another), the fraction of trials whose 95 %
// interval held the truth, per quantity. Exits 1 when a row is outside the 90-99 % goal band with evidence (binomial
// test).

#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/coverage/coverage_case.hpp"

using namespace timerig::coverage;

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 200;
  const std::string only = argc > 2 ? argv[2] : "";
  const long first = argc > 3 ? std::atol(argv[3]) : 1;
  Tally all;
  for (const CoverageCase& c : coverage_cases()) {
    if (c.name.find(only) == std::string::npos) {
      continue;
    }
    Tally tally;
    for (long s = first; s < first + seeds; ++s) {
      c.run(static_cast<std::uint64_t>(s), tally);
    }
    std::printf("== %s (%d seeds from %ld)\n%s", c.name.c_str(), seeds, first, tally.table().c_str());
    std::fflush(stdout);  // a long run shows each case as it finishes
    all.merge(tally);
  }
  bool ok = true;
  for (const Row& r : all.rows()) {
    ok = ok && judge(r) == Verdict::in_band;
  }
  std::printf("coverage: %s\n", ok ? "every quantity in the 90-99 % band" : "some quantity outside the band");
  return ok ? 0 : 1;
}
