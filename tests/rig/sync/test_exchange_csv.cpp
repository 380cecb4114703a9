#include <catch2/catch.hpp>

#include <fstream>

#include "core/errors.hpp"
#include "rig/sync/exchange_csv.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::rig;

TEST_CASE("recorded exchanges read back with rig ticks turned into rig time") {
  const auto path = test::scratch_dir("exchange-csv") / "x.csv";
  std::ofstream(path) << kExchangesCsvHeader << "\n1000000000,12500000,12500040,1001040000\n";
  const auto xs = read_exchanges_csv(path.string());
  REQUIRE(xs.size() == 1);
  CHECK(xs[0].t1.ns() == 1000000000);
  CHECK(xs[0].t2.ns() == 12500000000LL);  // 12.5 s of 1 MHz ticks
  CHECK(xs[0].t3 - xs[0].t2 == microseconds(40));
  CHECK(xs[0].rtt() == milliseconds(1));
}

TEST_CASE("a malformed exchange line is refused naming file and line") {
  const auto path = test::scratch_dir("exchange-csv-bad") / "x.csv";
  std::ofstream(path) << kExchangesCsvHeader << "\n1,2,3,4\n5,six,7,8\n";
  CHECK_THROWS_WITH(read_exchanges_csv(path.string()), Catch::Contains("x.csv:3") && Catch::Contains("six"));
}
