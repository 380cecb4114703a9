#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/errors.hpp"
#include "core/record/record.hpp"
#include "tests/support/schema.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::record;

namespace {
Record sample_record() {
  Provenance p;
  p.bench_name = "mock-bench";
  p.bench_file = "fixtures/benches/mock.yaml";
  p.software_version = "test";
  p.backends = {{"rig", "sim"}};
  p.seed = 7;
  p.simulated = true;
  Record r("sync", "1.0", p);
  r.subject() = {"rig", "sim-rig", "SIM-RIG-0001"};
  r.set_times("2026-01-01T00:00:00.000Z", "2026-01-01T00:10:00.000Z");
  return r;
}
}  // namespace

TEST_CASE("measurements are judged against their limits") {
  Limits l{.low = 0.0, .high = 10.0, .marginal_fraction = 0.1};
  CHECK(l.judge(5) == Outcome::pass);
  CHECK(l.judge(0.5) == Outcome::marginal);
  CHECK(l.judge(10.5) == Outcome::fail);
  CHECK(Limits{}.judge(1e9) == Outcome::unchecked);
  Record r = sample_record();
  // Measured, nothing judged: characterized, not passed.
  r.measure({.name = "exposure", .value = 4000.0, .unit = "us"});
  CHECK(r.outcome() == RecordOutcome::characterized);
  r.measure({.name = "offset_p99", .value = 12.0, .unit = "us", .uncertainty = 1.0, .limits = {.high = 50.0}});
  CHECK(r.outcome() == RecordOutcome::pass);
  r.measure({.name = "converge_s", .value = 45.0, .unit = "s", .limits = {.high = 30.0}});
  CHECK(r.outcome() == RecordOutcome::fail);
}

TEST_CASE("a device lost in a phase makes the record partial and aborted, not a crash") {
  Record r = sample_record();
  double t = 0;
  auto clock = [&] { return t; };
  CHECK(r.phase("connect", clock, [&] { t = 1; }));
  CHECK_FALSE(r.phase("measure", clock, [&] {
    t = 2;
    throw DeviceError("rig disconnected", /*lost=*/true);
  }));
  CHECK(r.partial());
  CHECK(r.outcome() == RecordOutcome::aborted);
  const auto j = r.to_json();
  CHECK(j["phases"][1]["status"] == "aborted");
  CHECK(j["partial"] == true);
  CHECK(test::validate_record_json(j, "partial") == 0);
}

TEST_CASE("records are written and re-read") {
  Record r = sample_record();
  r.measure({.name = "drift", .value = 23.1, .unit = "ppm", .uncertainty = 0.05});
  r.results()["drift_ppm"] = with_uncertainty(23.1, 0.05, "uncertainty_ppm");
  const auto dir = test::scratch_dir("record-test");
  const std::string path = r.write(dir.string());
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in);
  CHECK(j["record_id"] == r.id());
  CHECK(j["procedure"]["name"] == "sync");
  CHECK(j["measurements"][0]["unit"] == "ppm");
  CHECK(test::validate_record_json(j, "written") == 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("the schema rejects a malformed record") {
  auto j = sample_record().to_json();
  CHECK(test::validate_record_json(j, "good") == 0);
  j["conditions"] = "tepid";
  CHECK(test::validate_record_json(j, "bad-conditions") != 0);
  j = sample_record().to_json();
  j.erase("software_version");
  CHECK(test::validate_record_json(j, "missing") != 0);
}

TEST_CASE("two records never share an id") { CHECK(sample_record().id() != sample_record().id()); }
