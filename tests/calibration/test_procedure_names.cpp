// Procedure names are spelled in snake_case; records written before spelled two with hyphens
// ("trigger-sync", "pipeline-latency"). Such a record still imports (under its current name), and a
// store that holds them from before is migrated (schema version 3) to the current names, in their
// column and in their stored document, its append-only guards restored after.

#include <catch2/catch.hpp>

#include <string>

#include <fmt/format.h>

#include "calibration/backends.hpp"
#include "calibration/store.hpp"
#include "tests/calibration/record_builder.hpp"
#include "tests/calibration/store_fixture.hpp"

using namespace timerig;
using namespace timerig::calibration;

namespace {

nlohmann::json trigger_sync_record(const std::string& name) {
  auto r = test::base_record(name, "2026-01-05T00:00:00.000Z");
  r.subject() = {"camera_model", "acme-gs-640", ""};
  r.calibrate({.kind = "sensor_model",
               .key = "acme-gs-640",
               .quantity = "trigger_delay_us",
               .value = 18.0,
               .unit = "us",
               .uncertainty = 0.1});
  return r.to_json();
}

std::string sql_literal(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    out += c == '\'' ? std::string("''") : std::string(1, c);
  }
  return out + "'";
}

}  // namespace

TEST_CASE("a record written with the old spelling of its procedure imports under the current name") {
  test::TestStore t;
  auto store = open_store(t.url());
  const auto old = trigger_sync_record("trigger-sync");
  const auto imported = store->import_record(old);
  CHECK(imported.procedure == "trigger_sync");
  CHECK(store->record_json(old["record_id"].get<std::string>())["procedure"]["name"] == "trigger_sync");
}

TEST_CASE("a store holding records under the old names is migrated to the current ones") {
  test::TestStore t;
  // A version 1 store, its record written as version 1 did: the old name, the JSON in the row.
  open_store_at(t.url(), 1).reset();
  const auto r = trigger_sync_record("trigger-sync");
  const std::string id = r["record_id"].get<std::string>();
  REQUIRE(r.dump().find("\"name\":\"trigger-sync\"") != std::string::npos);
  REQUIRE(t.raw("INSERT INTO benches (name) VALUES ('mock-bench')") == "");
  REQUIRE(t.raw("INSERT INTO rigs (serial) VALUES ('SIM-RIG-0001')") == "");
  REQUIRE(t.raw(fmt::format(
              "INSERT INTO records (record_id, procedure, procedure_version, bench_id, bench_file, rig_id, "
              "rig_firmware, software_version, conditions, subject_kind, subject_model, subject_unit, outcome, "
              "partial, simulated, started_utc, ended_utc, imported_utc, record_json) VALUES ('{0}', "
              "'trigger-sync', '1.0', (SELECT id FROM benches), 'mock.yaml', (SELECT id FROM rigs), '0.1.0', '0.1.0', "
              "'cold', "
              "'camera_model', 'acme-gs-640', '', 'pass', 0, 1, '{1}', '{1}', '{1}', {2})",
              id, "2026-01-05T00:00:00.000Z", sql_literal(r.dump()))) == "");

  auto store = open_store(t.url());  // versions 2 (documents compressed) and 3 (names)
  CHECK(store->schema_version() == kSchemaVersion);
  CHECK(store->record_json(id)["procedure"]["name"] == "trigger_sync");
  std::string column;
  REQUIRE(t.raw("SELECT procedure FROM records", &column).empty());
  CHECK(column == "trigger_sync");
  // The rows are append-only again after the migration.
  CHECK_THAT(t.raw("UPDATE records SET procedure = 'x'"), Catch::Contains("append-only"));
  CHECK_THAT(t.raw("UPDATE record_documents SET text_bytes = 0"), Catch::Contains("append-only"));
}
