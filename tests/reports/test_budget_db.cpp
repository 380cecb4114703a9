// Budget stages `from: {db: ...}`: a calibration DB built by running the camera-latency procedure on
// the mock bench, read back through the latest value of a key/quantity.

#include <catch2/catch.hpp>

#include <filesystem>

#include "calibration/store.hpp"
#include "core/errors.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "reports/budget.hpp"
#include "reports/quantile_distribution.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::reports;

namespace {

struct CameraDb {
  std::filesystem::path dir;
  std::string db_path;
  std::string record_path;
  nlohmann::json record;
};

/// One camera-latency run on the mock bench, written to a file and imported into a fresh SQLite DB.
const CameraDb& camera_db() {
  static const CameraDb db = [] {
    CameraDb d;
    d.dir = test::scratch_dir("budget-db");
    Session session(SessionOptions{.bench_path = test::source_path("fixtures/benches/mock.yaml"),
                                   .out_dir = d.dir.string(),
                                   .seed = 11,
                                   .quiet = true});
    auto rec = procedures::camera_latency::run(session, procedures::camera_latency::Options{.flashes = 200});
    d.record = rec.to_json();
    d.record_path = rec.write(d.dir.string());
    d.db_path = (d.dir / "calibration.sqlite").string();
    calibration::open_store("sqlite://" + d.db_path)->import_record(d.record);
    return d;
  }();
  return db;
}

BudgetSpec budget_in(const std::filesystem::path& dir, const std::string& stages) {
  return parse_budget(config::ConfigNode::from_string(
      "budget: cam\nspeed_m_s: 10\nfreshness_budget_ms: 100\nstages:\n" + stages, (dir / "budget.yaml").string()));
}

std::string error_of(const std::filesystem::path& dir, const std::string& stages) {
  try {
    budget_in(dir, stages);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("a budget stage from the calibration DB is the histogram of the record its latest value names") {
  const auto& db = camera_db();
  const auto spec = budget_in(
      db.dir, "  - {name: from_db, from: {db: sqlite://" + db.db_path +
                  ", key: acme-gs-640, quantity: measure_to_arrival_p99_us}}\n  - {name: from_record, from: " +
                  db.record_path + "}\n");
  const auto r = compose(spec);
  REQUIRE(r.stages.size() == 2);
  const auto& a = r.stages[0];
  const auto& b = r.stages[1];
  CHECK(a.p50_ms == Approx(b.p50_ms).epsilon(1e-12));
  CHECK(a.p99_ms == Approx(b.p99_ms).epsilon(1e-12));
  CHECK(a.p999_ms == Approx(b.p999_ms).epsilon(1e-12));
  CHECK(a.mean_ms == Approx(b.mean_ms).epsilon(1e-12));
  // The histogram is the record's measured one: its p99 is close to the p99 the record stored.
  const double stored_p99_ms = db.record["results"]["measure_to_arrival_us"]["p99"].get<double>() / 1000.0;
  CHECK(a.p99_ms == Approx(stored_p99_ms).epsilon(0.05));
  const std::string id = db.record["record_id"];
  CHECK_THAT(a.source, Catch::Contains(db.db_path) && Catch::Contains("acme-gs-640") &&
                           Catch::Contains("measure_to_arrival_p99_us") && Catch::Contains(id));

  // A relative sqlite path (with or without the scheme) is read beside the budget file.
  const auto relative =
      budget_in(db.dir,
                "  - {name: cam, from: {db: calibration.sqlite, key: acme-gs-640, quantity: exposure_us}}\n"
                "  - {name: cam2, from: {db: 'sqlite://calibration.sqlite', key: acme-gs-640, quantity: "
                "exposure_us, plot: camera_latency_measure_to_arrival, unit: us}}\n");
  const auto rr = compose(relative);
  CHECK(rr.stages[0].p99_ms == Approx(a.p99_ms).epsilon(1e-12));
  CHECK(rr.stages[1].p99_ms == Approx(a.p99_ms).epsilon(1e-12));
}

TEST_CASE("without a histogram in the record a DB stage goes through the key's stored quantiles") {
  const auto& db = camera_db();
  const auto dir = db.dir / "quantiles";
  std::filesystem::create_directories(dir);
  // The same characterization stored once more without its histogram plot (as a record that kept
  // only its summary would be): the latest value now names that record.
  auto bare = db.record;
  bare["record_id"] = "00000000-0000-4000-8000-00000000b0d6";
  auto plots = nlohmann::json::array();
  for (const auto& p : bare["raw"]["plots"]) {
    if (p["kind"] != "histogram") {
      plots.push_back(p);
    }
  }
  bare["raw"]["plots"] = plots;
  const std::string url = "sqlite://" + (dir / "calibration.sqlite").string();
  calibration::open_store(url)->import_record(bare);

  const auto spec = budget_in(
      dir, "  - {name: cam, from: {db: calibration.sqlite, key: acme-gs-640, quantity: measure_to_arrival_p99_us}}\n");
  const auto r = compose(spec);
  const auto& cal = bare["results"]["calibration"];
  auto stored = [&](const std::string& q) {
    for (const auto& v : cal) {
      if (v["quantity"] == q) {
        return v["value"].get<double>() / 1000.0;
      }
    }
    FAIL("no " << q);
    return 0.0;
  };
  // Through the stored quantiles, to the resolution of the budget grid.
  const double grid_ms = (r.stages[0].p999_ms - r.stages[0].p50_ms) / 1000.0 + 0.002;
  CHECK(r.stages[0].p50_ms == Approx(stored("measure_to_arrival_p50_us")).margin(grid_ms));
  CHECK(r.stages[0].p99_ms == Approx(stored("measure_to_arrival_p99_us")).margin(grid_ms));
  CHECK(r.stages[0].p999_ms == Approx(stored("measure_to_arrival_p999_us")).margin(grid_ms));
  CHECK_THAT(r.stages[0].source, Catch::Contains("no histogram") && Catch::Contains("p50, p99, p99.9") &&
                                     Catch::Contains("00000000-0000-4000-8000-00000000b0d6"));
  // A quantity outside any quantile family has nothing to fall back on.
  CHECK_THAT(
      error_of(dir, "  - {name: cam, from: {db: calibration.sqlite, key: acme-gs-640, quantity: exposure_us}}\n"),
      Catch::Contains("budget.yaml:5") && Catch::Contains("stages[0].from") && Catch::Contains("no histogram plot") &&
          Catch::Contains("exposure_pNN_<unit>"));
}

TEST_CASE("DB stages with a bad URL, key, quantity or plot name file, line, key and what was looked for") {
  const auto& db = camera_db();
  const std::string url = "sqlite://" + db.db_path;
  CHECK_THAT(error_of(db.dir, "  - {name: c, from: {db: " + url + ", key: nope-cam, quantity: exposure_us}}\n"),
             Catch::Contains("budget.yaml:5") && Catch::Contains("stages[0].from") && Catch::Contains("nope-cam") &&
                 Catch::Contains("acme-gs-640"));
  CHECK_THAT(error_of(db.dir, "  - {name: c, from: {db: " + url + ", key: acme-gs-640, quantity: frame_p99_us}}\n"),
             Catch::Contains("stages[0].from") && Catch::Contains("frame_p99_us") &&
                 Catch::Contains("measure_to_arrival_p50_us"));
  CHECK_THAT(
      error_of(db.dir, "  - {name: c, from: {db: missing.sqlite, key: acme-gs-640, quantity: exposure_us}}\n"),
      Catch::Contains("budget.yaml:5") && Catch::Contains("stages[0].from.db") && Catch::Contains("missing.sqlite"));
  CHECK_FALSE(std::filesystem::exists(db.dir / "missing.sqlite"));  // never created by looking
  CHECK_THAT(error_of(db.dir, "  - {name: c, from: {db: 'mysql://x/y', key: acme-gs-640, quantity: exposure_us}}\n"),
             Catch::Contains("stages[0].from.db") && Catch::Contains("postgresql://"));
  CHECK_THAT(error_of(db.dir, "  - {name: c, from: {db: " + url +
                                  ", key: acme-gs-640, quantity: exposure_us, plot: no-such-plot}}\n"),
             Catch::Contains("stages[0].from") && Catch::Contains("no-such-plot"));
  CHECK_THAT(error_of(db.dir, "  - {name: c, from: {db: " + url + ", quantity: exposure_us}}\n"),
             Catch::Contains("stages[0].from.key"));
  CHECK_THAT(error_of(db.dir, "  - {name: c, from: {db: " + url + ", key: k, quantity: q, record: x.json}}\n"),
             Catch::Contains("record"));
}

TEST_CASE("a distribution through stored quantiles passes through each of them") {
  const auto d =
      distribution_through_quantiles({{0.5, 6e6}, {0.99, 9e6}, {0.999, 12e6}});  // p50 6 ms, p99 9 ms, p99.9 12 ms
  CHECK(d->quantile_ns(0.5) == Approx(6e6).epsilon(1e-3));
  CHECK(d->quantile_ns(0.99) == Approx(9e6).epsilon(1e-3));
  CHECK(d->quantile_ns(0.999) == Approx(12e6).epsilon(1e-3));
  CHECK(d->lower_ns() == Approx(6e6 - 0.5 * 3e6 / 0.49).epsilon(1e-3));  // the first segment mirrored
  CHECK(d->upper_ns() == Approx(12e6 + 3e6 / 9).epsilon(1e-3));          // the last slope to p = 1
  CHECK(quantile_of_tag("p50") == Approx(0.5));
  CHECK(quantile_of_tag("p999") == Approx(0.999));
  CHECK(quantile_of_tag("p5") == Approx(0.05));
  CHECK_FALSE(quantile_of_tag("max"));
  CHECK_FALSE(quantile_of_tag("p"));
  CHECK_THROWS_AS(distribution_through_quantiles({{0.5, 6e6}}), BadInput);
  CHECK_THROWS_AS(distribution_through_quantiles({{0.5, 6e6}, {0.99, 5e6}}), BadInput);
}
