// A budget stage `from: {db: postgresql://...}`: the lab's shared calibration DB on PostgreSQL (the
// throw-away server the calibration suite's ctest fixture starts on loopback) gives the same stage
// as the record it names, and a bad key names the server's keys.

#include <catch2/catch.hpp>

#include "calibration/store.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "reports/budget.hpp"
#include "tests/calibration/store_fixture.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::reports;

TEST_CASE("a budget stage from a PostgreSQL calibration DB is the histogram of the record it names") {
  test::TestStore store;
  REQUIRE(test::TestStore::postgres());
  const auto dir = test::scratch_dir("budget-db-postgres");
  Session session(SessionOptions{.bench_path = test::source_path("fixtures/benches/mock.yaml"),
                                 .out_dir = dir.string(),
                                 .seed = 11,
                                 .quiet = true});
  auto rec = procedures::camera_latency::run(session, procedures::camera_latency::Options{.flashes = 200});
  const auto record_path = rec.write(dir.string());
  calibration::open_store(store.url())->import_record(rec.to_json());

  const auto budget = [&](const std::string& stages) {
    return parse_budget(config::ConfigNode::from_string(
        "budget: cam\nspeed_m_s: 10\nfreshness_budget_ms: 100\nstages:\n" + stages, (dir / "budget.yaml").string()));
  };
  const auto r = compose(budget("  - {name: from_db, from: {db: '" + store.url() +
                                "', key: acme-gs-640, quantity: measure_to_arrival_p99_us}}\n"
                                "  - {name: from_record, from: " +
                                record_path + "}\n"));
  REQUIRE(r.stages.size() == 2);
  CHECK(r.stages[0].p50_ms == Approx(r.stages[1].p50_ms).epsilon(1e-12));
  CHECK(r.stages[0].p99_ms == Approx(r.stages[1].p99_ms).epsilon(1e-12));
  CHECK(r.stages[0].p999_ms == Approx(r.stages[1].p999_ms).epsilon(1e-12));
  CHECK_THAT(r.stages[0].source, Catch::Contains(rec.id()) && Catch::Contains("measure_to_arrival_p99_us"));

  std::string error = "no error";
  try {
    budget("  - {name: c, from: {db: '" + store.url() + "', key: nope-cam, quantity: exposure_us}}\n");
  } catch (const std::exception& e) {
    error = e.what();
  }
  CHECK_THAT(error, Catch::Contains("budget.yaml:5") && Catch::Contains("stages[0].from") &&
                        Catch::Contains("nope-cam") && Catch::Contains("acme-gs-640"));
}
