#include "calibration/migrations.hpp"

#include <string>
#include <utility>

#include "calibration/record_document.hpp"

namespace timerig::calibration {

namespace {

/// Version 2's move: each record's JSON text out of records.record_json into a compressed
/// record_documents row, one record at a time (a large store never sits in memory at once), and
/// each value's record start time beside it.
void compress_record_documents(const RunSql& sql) {
  sql("UPDATE calibration_values SET started_utc = (SELECT r.started_utc FROM records r WHERE r.id = "
      "calibration_values.record_row)",
      {});
  for (const auto& id_row : sql("SELECT id FROM records ORDER BY id", {})) {
    const auto row = sql("SELECT record_json FROM records WHERE id = ?", {id_row[0]});
    const auto& text = std::get<std::string>(row.at(0).at(0));
    sql("INSERT INTO record_documents (record_row, encoding, text_bytes, body) VALUES (?, ?, ?, ?)",
        {id_row[0], Store::SqlValue{std::string(kZstdJson)}, Store::SqlValue{static_cast<std::int64_t>(text.size())},
         Store::SqlValue{Store::Blob{compress_record_text(text)}}});
  }
}

/// Version 3's rewrite: the records stored under a procedure's old spelling take the snake_case
/// one, in the records table and in their document (whose text is compact, so the name appears
/// exactly as "name":"trigger-sync"), one record at a time.
void rename_procedures(const RunSql& sql) {
  const std::pair<std::string, std::string> renames[] = {{"trigger-sync", "trigger_sync"},
                                                         {"pipeline-latency", "pipeline_latency"}};
  for (const auto& [from, to] : renames) {
    const std::string old_name = "\"name\":\"" + from + "\"";
    const std::string new_name = "\"name\":\"" + to + "\"";
    for (const auto& id_row : sql("SELECT id, record_id FROM records WHERE procedure = ? ORDER BY id", {from})) {
      const auto row = sql("SELECT text_bytes, body FROM record_documents WHERE record_row = ?", {id_row[0]});
      if (row.empty()) {
        continue;
      }
      const auto& size = row.at(0).at(0);
      const auto* bytes = std::get_if<std::int64_t>(&size);
      std::string text = decompress_record_text(
          std::get<Store::Blob>(row.at(0).at(1)).bytes,
          static_cast<std::size_t>(bytes != nullptr ? *bytes : std::stoll(std::get<std::string>(size))),
          "record " + std::get<std::string>(id_row[1]));
      for (auto at = text.find(old_name); at != std::string::npos; at = text.find(old_name, at + new_name.size())) {
        text.replace(at, old_name.size(), new_name);
      }
      sql("UPDATE record_documents SET text_bytes = ?, body = ? WHERE record_row = ?",
          {Store::SqlValue{static_cast<std::int64_t>(text.size())},
           Store::SqlValue{Store::Blob{compress_record_text(text)}}, id_row[0]});
    }
    sql("UPDATE records SET procedure = ? WHERE procedure = ?", {to, from});
  }
}

}  // namespace

const std::vector<Migration>& migrations() {
  // Version 1: benches, rigs, sensor models, units, airframes and where each actuator unit sat,
  // records (full JSON and the provenance columns), and the calibration values they carried.
  // Names, serials and record ids are unique; everything else is appended.
  static const std::vector<Migration> list = {
      {1,
       "calibration store: benches, rigs, sensor models, units, airframes, records, values",
       R"sql(
CREATE TABLE benches (
  id {id},
  name TEXT NOT NULL UNIQUE
);
CREATE TABLE rigs (
  id {id},
  serial TEXT NOT NULL UNIQUE
);
CREATE TABLE sensor_models (
  id {id},
  name TEXT NOT NULL UNIQUE
);
CREATE TABLE units (
  id {id},
  kind TEXT NOT NULL CHECK (kind IN ('actuator_unit', 'rig_unit')),
  serial TEXT NOT NULL UNIQUE,
  model TEXT NOT NULL
);
CREATE TABLE airframes (
  id {id},
  name TEXT NOT NULL UNIQUE
);
CREATE TABLE records (
  id {id},
  record_id TEXT NOT NULL UNIQUE,
  procedure TEXT NOT NULL,
  procedure_version TEXT NOT NULL,
  bench_id BIGINT NOT NULL REFERENCES benches(id),
  bench_file TEXT NOT NULL,
  rig_id BIGINT NOT NULL REFERENCES rigs(id),
  rig_firmware TEXT NOT NULL,
  software_version TEXT NOT NULL,
  conditions TEXT NOT NULL,
  subject_kind TEXT NOT NULL,
  subject_model TEXT NOT NULL,
  subject_unit TEXT NOT NULL,
  outcome TEXT NOT NULL,
  partial INTEGER NOT NULL,
  simulated INTEGER NOT NULL,
  started_utc TEXT NOT NULL,
  ended_utc TEXT NOT NULL,
  imported_utc TEXT NOT NULL,
  record_json TEXT NOT NULL
);
CREATE TABLE actuator_installations (
  id {id},
  record_row BIGINT NOT NULL REFERENCES records(id),
  airframe_id BIGINT NOT NULL REFERENCES airframes(id),
  unit_id BIGINT NOT NULL REFERENCES units(id),
  position TEXT NOT NULL,
  esc_node_id BIGINT,
  UNIQUE (record_row, unit_id)
);
CREATE TABLE calibration_values (
  id {id},
  record_row BIGINT NOT NULL REFERENCES records(id),
  kind TEXT NOT NULL CHECK (kind IN ('sensor_model', 'actuator_unit', 'rig_unit')),
  key TEXT NOT NULL,
  sensor_model_id BIGINT REFERENCES sensor_models(id),
  unit_id BIGINT REFERENCES units(id),
  model TEXT NOT NULL,
  airframe TEXT NOT NULL,
  position TEXT NOT NULL,
  esc_node_id BIGINT,
  quantity TEXT NOT NULL,
  value {real} NOT NULL,
  unit TEXT NOT NULL,
  uncertainty {real} CHECK (uncertainty IS NULL OR uncertainty >= 0),
  ci95_low {real},
  ci95_high {real},
  CHECK ((sensor_model_id IS NULL) <> (unit_id IS NULL)),
  UNIQUE (record_row, key, quantity)
);
CREATE INDEX calibration_values_by_key ON calibration_values (key, quantity);
CREATE INDEX records_by_start ON records (started_utc);
)sql",
       {"records", "calibration_values", "actuator_installations", "benches", "rigs", "sensor_models", "units",
        "airframes", "schema_migrations"}},
      // Version 2: a record's JSON is mostly its raw samples; keep it zstd-compressed in a table of
      // its own, byte for byte, so that the rows the queries read stay small. Each value carries its
      // record's start time, so that a unit's history and its latest values are index ranges.
      {2,
       "record documents: each record's JSON text zstd-compressed, out of the records table; values indexed "
       "by key and start time",
       R"sql(
CREATE TABLE record_documents (
  record_row BIGINT PRIMARY KEY REFERENCES records(id),
  encoding TEXT NOT NULL CHECK (encoding IN ('zstd-json')),
  text_bytes BIGINT NOT NULL CHECK (text_bytes >= 0),
  body {blob} NOT NULL
);
ALTER TABLE calibration_values ADD COLUMN started_utc TEXT NOT NULL DEFAULT '';
)sql",
       {"record_documents"},
       compress_record_documents,
       R"sql(
ALTER TABLE records DROP COLUMN record_json;
DROP INDEX calibration_values_by_key;
CREATE INDEX calibration_values_by_series ON calibration_values (key, quantity, started_utc, record_row, id);
CREATE INDEX calibration_values_by_unit ON calibration_values (key, kind, started_utc, record_row, id);
)sql",
       {"calibration_values"}},
      // Version 3: procedure names are spelled in snake_case everywhere. Records stored before
      // under "trigger-sync" and "pipeline-latency" take the new names, in their column and in
      // their document (rename_procedures).
      {3,
       "procedure names in snake_case: trigger-sync -> trigger_sync, pipeline-latency -> pipeline_latency",
       "",
       {},
       rename_procedures,
       "",
       {"records", "record_documents"}},
      // Version 4: the queries across the store (db units, drift, the fleet page) start from the
      // list of series and of the records that calibrated each unit; kept beside the values as they
      // are imported, they are index ranges instead of a DISTINCT over every value (240,000 rows at
      // 10,000 commissionings of quads).
      {4,
       "series index: every (kind, key, quantity) the values name, and every record that calibrated a key",
       R"sql(
CREATE TABLE calibration_series (
  id {id},
  kind TEXT NOT NULL,
  key TEXT NOT NULL,
  quantity TEXT NOT NULL,
  UNIQUE (key, quantity, kind)
);
CREATE TABLE calibrated_by (
  id {id},
  kind TEXT NOT NULL,
  key TEXT NOT NULL,
  record_row BIGINT NOT NULL REFERENCES records(id),
  UNIQUE (key, kind, record_row)
);
INSERT INTO calibration_series (kind, key, quantity)
  SELECT DISTINCT kind, key, quantity FROM calibration_values;
INSERT INTO calibrated_by (kind, key, record_row)
  SELECT DISTINCT kind, key, record_row FROM calibration_values;
)sql",
       {"calibration_series", "calibrated_by"}},
  };
  return list;
}

}  // namespace timerig::calibration
