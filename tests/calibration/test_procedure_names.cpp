// Procedure names are spelled in snake_case; records written before spelled two with hyphens
// ("trigger-sync", "pipeline-latency"). Such a record still imports (under its current name), and a
// store that holds them from before is migrated (schema version 2) to the current names, in their
// column and in their JSON, its append-only guard restored after.

#include <sqlite3.h>

#include <catch2/catch.hpp>

#include <string>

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

/// Runs SQL on the store's file directly; the error, or "" when it ran.
std::string raw_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open " + path;
  }
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  std::string message = rc == SQLITE_OK ? "" : (error != nullptr ? error : "failed");
  sqlite3_free(error);
  sqlite3_close(db);
  return message;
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
  if (test::TestStore::postgres()) {
    SUCCEED("the raw downgrade below is SQLite's; the migration's SQL is the same on PostgreSQL");
    return;
  }
  test::TestStore t;
  std::string id;
  {
    auto store = open_store(t.url());
    const auto r = trigger_sync_record("trigger_sync");
    id = r["record_id"].get<std::string>();
    store->import_record(r);
  }
  // Back to what a version-1 store held: the old name, and no version 2.
  const auto downgraded = raw_sql(t.sqlite_path(),
          "DROP TRIGGER records_no_update; DROP TRIGGER schema_migrations_no_delete;"
          "UPDATE records SET procedure = 'trigger-sync', record_json = REPLACE(record_json, "
          "'\"name\":\"trigger_sync\"', '\"name\":\"trigger-sync\"');"
          "DELETE FROM schema_migrations WHERE version = 2;"
          "CREATE TRIGGER records_no_update BEFORE UPDATE ON records BEGIN SELECT RAISE(ABORT, 'records is "
          "append-only'); END;"
          "CREATE TRIGGER schema_migrations_no_delete BEFORE DELETE ON schema_migrations BEGIN SELECT "
          "RAISE(ABORT, 'schema_migrations is append-only'); END;");
  REQUIRE(downgraded.empty());
  auto store = open_store(t.url());
  CHECK(store->schema_version() == 2);
  CHECK(store->record_json(id)["procedure"]["name"] == "trigger_sync");
  // The rows are append-only again after the migration.
  CHECK_THAT(raw_sql(t.sqlite_path(), "UPDATE records SET procedure = 'x';"), Catch::Contains("append-only"));
}
