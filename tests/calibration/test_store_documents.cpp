// How the store keeps records: compressed, byte for byte, bit for bit; damage found on reading; and
// a store written before documents were compressed, migrated in place. Run against SQLite and
// against a real PostgreSQL server.

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>

#include "calibration/backends.hpp"
#include "calibration/store.hpp"
#include "core/errors.hpp"
#include "tests/calibration/record_builder.hpp"
#include "tests/calibration/store_fixture.hpp"

using namespace timerig;
using namespace timerig::calibration;
using timerig::test::TestStore;

namespace {

/// Every double of a JSON tree, in document order.
void doubles_of(const nlohmann::json& j, std::vector<double>& out) {
  if (j.is_number_float()) {
    out.push_back(j.get<double>());
  } else if (j.is_structured()) {
    for (const auto& item : j) {
      doubles_of(item, out);
    }
  }
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::string sql_literal(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    out += c == '\'' ? std::string("''") : std::string(1, c);
  }
  return out + "'";
}

std::string stored_body_bytes(const TestStore& t) {
  std::string bytes;
  const std::string error = t.raw(TestStore::postgres() ? "SELECT SUM(octet_length(body)) FROM record_documents"
                                                        : "SELECT SUM(length(body)) FROM record_documents",
                                  &bytes);
  REQUIRE(error.empty());
  return bytes;
}

}  // namespace

TEST_CASE("a record comes back byte for byte and its raw samples bit for bit, compressed in the store") {
  TestStore t;
  auto store = open_store(t.url());
  auto record =
      test::with_raw_samples(test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors()), 20000, 17);
  // Doubles that text round trips get wrong when written short: subnormals, negative zero, extremes.
  record["raw"]["edge_cases"] = {
      -0.0, 4.9406564584124654e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 0.1 + 0.2, 1.0 / 3.0};
  const std::string text = record.dump();
  store->import_record(record);

  const std::string id = record["record_id"].get<std::string>();
  CHECK(store->record_text(id) == text);
  std::vector<double> before;
  std::vector<double> after;
  doubles_of(record, before);
  doubles_of(store->record_json(id), after);
  CHECK(before.size() > 40000);
  CHECK(same_bits(before, after));
  CHECK(std::signbit(store->record_json(id)["raw"]["edge_cases"][0].get<double>()));
  // Kept compressed: these samples carry ~3.3 bits of information per digit of their text.
  CHECK(std::stoull(stored_body_bytes(t)) < text.size() / 2);
  // ...and out of the records table the queries read.
  std::string columns;
  REQUIRE(t.raw(TestStore::postgres()
                    ? "SELECT COUNT(*) FROM information_schema.columns WHERE table_name = 'records' AND "
                      "column_name = 'record_json'"
                    : "SELECT COUNT(*) FROM pragma_table_info('records') WHERE name = 'record_json'",
                &columns)
              .empty());
  CHECK(columns == "0");
}

TEST_CASE("a damaged stored document is an I/O error naming the record, never a wrong record") {
  TestStore t;
  auto store = open_store(t.url());
  const auto record = test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors());
  store->import_record(record);
  const std::string id = record["record_id"].get<std::string>();
  // Past the append-only guard, as a failing disk or a hand edit would be.
  if (TestStore::postgres()) {
    REQUIRE(t.raw("ALTER TABLE record_documents DISABLE TRIGGER USER").empty());
    REQUIRE(t.raw("UPDATE record_documents SET body = overlay(body placing '\\x00ff'::bytea from 20)").empty());
  } else {
    REQUIRE(t.raw("DROP TRIGGER record_documents_no_update").empty());
    REQUIRE(t.raw("UPDATE record_documents SET body = CAST(substr(body, 1, 19) || x'00ff' || substr(body, 22) AS BLOB)")
                .empty());
  }
  CHECK_THROWS_AS(store->record_json(id), StoreError);
  CHECK_THROWS_WITH(store->record_json(id), Catch::Contains(id) && Catch::Contains("damaged"));
  // The typed values do not depend on the document.
  CHECK(store->show("MOT-A1001").latest.size() == 2);
}

TEST_CASE("a version 1 store is migrated: its records compressed byte for byte and the old column dropped") {
  TestStore t;
  open_store_at(t.url(), 1).reset();
  std::string version;
  REQUIRE(t.raw("SELECT MAX(version) FROM schema_migrations", &version).empty());
  REQUIRE(version == "1");
  // Rows as the version 1 import wrote them: the record's JSON text in records.record_json.
  REQUIRE(t.raw("INSERT INTO benches (name) VALUES ('mock-bench')").empty());
  REQUIRE(t.raw("INSERT INTO rigs (serial) VALUES ('SIM-RIG-0001')").empty());
  REQUIRE(t.raw("INSERT INTO sensor_models (name) VALUES ('acme-gs-640')").empty());
  std::vector<std::string> ids;
  std::vector<std::string> texts;
  for (int i = 1; i <= 3; ++i) {
    // Started in the opposite order to their rows: the latest value is found by start time.
    const std::string started = fmt::format("2026-0{}-10T09:00:00.000Z", 4 - i);
    const auto record = test::with_raw_samples(test::camera_record(started, "acme-gs-640", 900.0 + i, 12000.0), 8000,
                                               static_cast<unsigned>(i));
    ids.push_back(record["record_id"].get<std::string>());
    texts.push_back(record.dump());
    REQUIRE(t.raw(fmt::format(
                      "INSERT INTO records (record_id, procedure, procedure_version, bench_id, bench_file, rig_id, "
                      "rig_firmware, software_version, conditions, subject_kind, subject_model, subject_unit, "
                      "outcome, partial, simulated, started_utc, ended_utc, imported_utc, record_json) VALUES ('{0}', "
                      "'led_latency', '1.0', (SELECT id FROM benches), 'mock.yaml', (SELECT id FROM rigs), '0.1.0', "
                      "'0.1.0', 'cold', 'camera_model', 'acme-gs-640', 'CAM-0001', 'pass', 0, 1, '{1}', '{1}', '{1}', "
                      "{2})",
                      ids.back(), started, sql_literal(texts.back())))
                .empty());
    REQUIRE(t.raw(fmt::format("INSERT INTO calibration_values (record_row, kind, key, sensor_model_id, model, "
                              "airframe, position, quantity, value, unit, uncertainty) VALUES ((SELECT id FROM "
                              "records WHERE record_id = '{}'), 'sensor_model', 'acme-gs-640', (SELECT id FROM "
                              "sensor_models), '', '', '', 'stamp_to_measure_us', {}, 'us', 20)",
                              ids.back(), 900 + i))
                .empty());
  }
  const auto size_before = TestStore::postgres() ? std::uintmax_t{0} : std::filesystem::file_size(t.sqlite_path());

  auto store = open_store(t.url());
  CHECK(store->schema_version() == kSchemaVersion);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    CHECK(store->record_text(ids[i]) == texts[i]);
  }
  const auto history = store->history("acme-gs-640");
  REQUIRE(history.size() == 3);
  CHECK(history.front().values.at(0).value.value == 903.0);  // started first, stored last
  CHECK(store->show("acme-gs-640").latest.at(0).value.value == 901.0);
  // The series index (version 4) holds what the values stored before named.
  const auto units = store->units();
  REQUIRE(units.size() == 1);
  CHECK(units[0].key == "acme-gs-640");
  CHECK(units[0].commissionings == 3);
  CHECK(store->drift({0.001, 0.30, 3}).size() == 1);  // 901 against 902
  std::string unstamped;
  REQUIRE(t.raw("SELECT COUNT(*) FROM calibration_values WHERE started_utc <> (SELECT r.started_utc FROM records r "
                "WHERE r.id = calibration_values.record_row)",
                &unstamped)
              .empty());
  CHECK(unstamped == "0");
  CHECK_THAT(t.raw("UPDATE record_documents SET encoding = 'zstd-json'"), Catch::Contains("append-only"));
  // The values' guard, lifted while the migration stamped them, is back.
  CHECK_THAT(t.raw("UPDATE calibration_values SET value = 1"), Catch::Contains("append-only"));
  std::string applied;
  REQUIRE(t.raw("SELECT COUNT(*) FROM schema_migrations", &applied).empty());
  CHECK(applied == std::to_string(kSchemaVersion));
  if (!TestStore::postgres()) {
    store.reset();
    // The moved text's pages went back to the file system.
    CHECK(std::filesystem::file_size(t.sqlite_path()) < size_before / 2);
  }
  // New imports land beside the migrated ones.
  auto again = open_store(t.url());
  again->import_record(test::camera_record("2026-04-10T09:00:00.000Z", "acme-gs-640", 950.0, 12000.0));
  CHECK(again->history("acme-gs-640").size() == 4);
}
