// The backend-independent part of the store: migrations, the import transaction and the queries,
// written once against the small SQL layer each backend implements.

#include "calibration/store.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include <fmt/format.h>

#include "calibration/migrations.hpp"
#include "calibration/record_check.hpp"
#include "calibration/record_document.hpp"
#include "calibration/transient_retry.hpp"
#include "core/record/procedure_names.hpp"

namespace timerig::calibration {

namespace {

using SqlValue = Store::SqlValue;
using SqlRow = Store::SqlRow;

SqlValue text(const std::string& s) { return SqlValue{s}; }
SqlValue maybe(const std::optional<double>& v) { return v ? SqlValue{*v} : SqlValue{}; }
SqlValue maybe(const std::optional<std::int64_t>& v) { return v ? SqlValue{*v} : SqlValue{}; }

std::int64_t as_int(const SqlValue& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) {
    return *i;
  }
  if (const auto* d = std::get_if<double>(&v)) {
    return static_cast<std::int64_t>(*d);
  }
  throw StoreError("calibration store: expected an integer column");
}

double as_double(const SqlValue& v) {
  if (const auto* d = std::get_if<double>(&v)) {
    return *d;
  }
  if (const auto* i = std::get_if<std::int64_t>(&v)) {
    return static_cast<double>(*i);
  }
  throw StoreError("calibration store: expected a numeric column");
}

std::optional<double> as_optional_double(const SqlValue& v) {
  if (std::holds_alternative<std::monostate>(v)) {
    return std::nullopt;
  }
  return as_double(v);
}

std::optional<std::int64_t> as_optional_int(const SqlValue& v) {
  if (std::holds_alternative<std::monostate>(v)) {
    return std::nullopt;
  }
  return as_int(v);
}

std::string as_text(const SqlValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) {
    return *s;
  }
  if (std::holds_alternative<std::monostate>(v)) {
    return {};
  }
  throw StoreError("calibration store: expected a text column");
}

const std::string& as_bytes(const SqlValue& v) {
  if (const auto* b = std::get_if<Store::Blob>(&v)) {
    return b->bytes;
  }
  throw StoreError("calibration store: expected a bytes column");
}

/// The median of `sorted` without its element at `skip`: the population a unit is judged against
/// is the model's other units, and this is O(1) per unit instead of a sort of the others each.
double median_without(const std::vector<double>& sorted, std::size_t skip) {
  const std::size_t m = sorted.size() - 1;
  const auto at = [&](std::size_t k) { return sorted[k < skip ? k : k + 1]; };
  return m % 2 == 1 ? at(m / 2) : 0.5 * (at(m / 2 - 1) + at(m / 2));
}

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

}  // namespace

Store::~Store() = default;

void Store::migrate(int version) {
  // A store already at this schema is opened without a write transaction, so that a reader (db
  // units, history, drift, report) neither waits for the write lock other benches hold nor pays
  // for the integrity check a write runs first. A store without a migrations table, or one this
  // read cannot answer, takes the locked path below, which reports what is wrong.
  try {
    const int current = schema_version();
    if (current >= version && current <= kSchemaVersion) {
      return;
    }
  } catch (const StoreError&) {
  }
  const bool moved_documents = retry_transient(
      {}, [this](const StoreError& e) { return is_transient(e); }, "calibration store: migration",
      [this, version](std::size_t) {
        begin_write();
        try {
          lock_schema();
          execute_script(
              "CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, description TEXT NOT NULL, "
              "applied_utc TEXT NOT NULL)");
          const int current =
              static_cast<int>(as_int(query("SELECT COALESCE(MAX(version), 0) FROM schema_migrations", {})[0][0]));
          if (current > kSchemaVersion) {
            throw StoreError(fmt::format(
                "calibration store has schema version {}, newer than the {} this timerig knows: upgrade timerig",
                current, kSchemaVersion));
          }
          bool converted = false;
          for (const auto& m : migrations()) {
            if (m.version <= current || m.version > version) {
              continue;
            }
            for (const auto& table : m.rewritten_tables) {
              execute_script(drop_append_only_ddl(table));
            }
            if (!m.ddl.empty()) {
              execute_script(ddl(m.ddl));
            }
            for (const auto& table : m.append_only_tables) {
              execute_script(append_only_ddl(table));
            }
            if (m.convert) {
              m.convert(
                  [this](const std::string& sql, const std::vector<SqlValue>& params) { return query(sql, params); });
              converted = converted || current > 0;
            }
            if (!m.ddl_after.empty()) {
              execute_script(ddl(m.ddl_after));
            }
            for (const auto& table : m.rewritten_tables) {
              execute_script(append_only_ddl(table));
            }
            query(ddl("INSERT INTO schema_migrations (version, description, applied_utc) VALUES (?, ?, {now})"),
                  {SqlValue{std::int64_t{m.version}}, text(m.description)});
          }
          commit();
          return converted;
        } catch (...) {
          rollback();
          throw;
        }
      });
  if (moved_documents) {
    reclaim_space();
  }
}

int Store::schema_version() {
  return static_cast<int>(as_int(query("SELECT COALESCE(MAX(version), 0) FROM schema_migrations", {})[0][0]));
}

bool Store::contains_record(const std::string& record_id) {
  return !query("SELECT id FROM records WHERE record_id = ?", {text(record_id)}).empty();
}

std::size_t Store::record_count() {
  return static_cast<std::size_t>(as_int(query("SELECT COUNT(*) FROM records", {})[0][0]));
}

std::size_t Store::value_count() {
  return static_cast<std::size_t>(as_int(query("SELECT COUNT(*) FROM calibration_values", {})[0][0]));
}

ImportResult Store::import_record(const nlohmann::json& as_written, const BeforeCommit& before_commit) {
  // A record written before procedure names were spelled in snake_case is stored under its name now.
  const nlohmann::json record = record::with_current_procedure_name(as_written);
  std::string source = "record";
  if (record.is_object() && record.contains("record_id") && record["record_id"].is_string()) {
    source = "record " + record["record_id"].get<std::string>();
  }
  const CheckedRecord checked = check_record(record, source);
  // Compressed before the transaction, so that other benches do not wait for it.
  const std::string text = record.dump();
  const SqlValue document{Blob{compress_record_text(text)}};
  return retry_transient(
      {}, [this](const StoreError& e) { return is_transient(e); }, "calibration store: " + source,
      [&](std::size_t attempt) {
        ImportResult r = import_checked(checked, source, text.size(), document, before_commit);
        r.attempts = attempt;
        return r;
      });
}

ImportResult Store::import_checked(const CheckedRecord& checked, const std::string& source, std::size_t text_bytes,
                                   const SqlValue& document, const BeforeCommit& before_commit) {
  const auto& p = checked.provenance;
  // The names this record refers to, each table's in sorted order: every writer takes their row
  // locks in the same order, so two imports that share units wait for each other but never deadlock.
  std::set<std::string> airframes;
  std::set<std::string> sensor_models;
  std::map<std::string, const CalibrationValue*> units;  // serial -> its first value in the record
  for (const auto& v : checked.values) {
    if (v.kind == "sensor_model") {
      sensor_models.insert(v.key);
    } else {
      units.emplace(v.key, &v);
      if (v.kind == "actuator_unit") {
        airframes.insert(v.airframe);
      }
    }
  }
  // Inserts a name into a table of unique names (or finds it) and returns its id. ON CONFLICT DO
  // NOTHING lets two writers name the same bench at once: the second waits, then finds the row.
  auto name_id = [this](const std::string& table, const std::string& column, const std::string& name) {
    query(fmt::format("INSERT INTO {0} ({1}) VALUES (?) ON CONFLICT ({1}) DO NOTHING", table, column), {text(name)});
    return as_int(query(fmt::format("SELECT id FROM {} WHERE {} = ?", table, column), {text(name)}).at(0).at(0));
  };

  ImportResult result;
  result.record_id = p.record_id;
  result.procedure = p.procedure;
  begin_write();
  try {
    if (!query("SELECT id FROM records WHERE record_id = ?", {text(p.record_id)}).empty()) {
      throw BadInput(fmt::format("{}: already imported (record ids are unique; nothing changed)", source));
    }
    const std::int64_t bench_id = name_id("benches", "name", p.bench);
    const std::int64_t rig_id = name_id("rigs", "serial", p.rig_serial);
    std::map<std::string, std::int64_t> airframe_ids;
    for (const auto& name : airframes) {
      airframe_ids[name] = name_id("airframes", "name", name);
    }
    std::map<std::string, std::int64_t> sensor_model_ids;
    for (const auto& name : sensor_models) {
      sensor_model_ids[name] = name_id("sensor_models", "name", name);
    }
    std::map<std::string, SqlValue> unit_ids;
    for (const auto& [serial, v] : units) {
      query("INSERT INTO units (kind, serial, model) VALUES (?, ?, ?) ON CONFLICT (serial) DO NOTHING",
            {text(v->kind), text(serial), text(v->model)});
      const auto unit = query("SELECT id, kind, model FROM units WHERE serial = ?", {text(serial)}).at(0);
      unit_ids[serial] = unit[0];
      if (as_text(unit[1]) != v->kind) {
        throw BadInput(fmt::format("{}: unit '{}' is stored as a {}, the record calls it a {} (nothing changed)",
                                   source, serial, as_text(unit[1]), v->kind));
      }
    }
    std::int64_t record_row = 0;
    try {
      record_row = as_int(
          query(ddl("INSERT INTO records (record_id, procedure, procedure_version, bench_id, bench_file, rig_id, "
                    "rig_firmware, software_version, conditions, subject_kind, subject_model, subject_unit, outcome, "
                    "partial, simulated, started_utc, ended_utc, imported_utc) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, {now}) RETURNING id"),
                {text(p.record_id), text(p.procedure), text(p.procedure_version), SqlValue{bench_id},
                 text(checked.bench_file), SqlValue{rig_id}, text(p.rig_firmware), text(p.software_version),
                 text(p.conditions), text(checked.subject_kind), text(checked.subject_model),
                 text(checked.subject_unit), text(p.outcome), SqlValue{std::int64_t{checked.partial}},
                 SqlValue{std::int64_t{p.simulated}}, text(p.started_utc), text(p.ended_utc)})
              .at(0)
              .at(0));
    } catch (const StoreError& e) {
      if (is_unique_violation(e)) {
        throw BadInput(fmt::format("{}: already imported (record ids are unique; nothing changed)", source));
      }
      throw;
    }
    query("INSERT INTO record_documents (record_row, encoding, text_bytes, body) VALUES (?, ?, ?, ?)",
          {SqlValue{record_row}, text(std::string(kZstdJson)), SqlValue{static_cast<std::int64_t>(text_bytes)},
           document});

    for (const auto& v : checked.values) {
      // The value this one supersedes: the latest of the same key and quantity so far.
      const auto previous = query(
          "SELECT v.value, r.record_id, v.started_utc FROM calibration_values v JOIN records r ON r.id = v.record_row "
          "WHERE v.key = ? AND v.quantity = ? AND v.record_row <> ? ORDER BY v.started_utc DESC, v.record_row DESC, "
          "v.id DESC LIMIT 1",
          {text(v.key), text(v.quantity), SqlValue{record_row}});

      SqlValue sensor_model_id;
      SqlValue unit_id;
      if (v.kind == "sensor_model") {
        sensor_model_id = SqlValue{sensor_model_ids.at(v.key)};
      } else {
        const auto unit = query("SELECT kind, model FROM units WHERE serial = ?", {text(v.key)}).at(0);
        if (as_text(unit[0]) != v.kind) {
          throw BadInput(fmt::format("{}: unit '{}' is stored as a {}, the record calls it a {} (nothing changed)",
                                     source, v.key, as_text(unit[0]), v.kind));
        }
        if (!v.model.empty() && !as_text(unit[1]).empty() && as_text(unit[1]) != v.model) {
          throw BadInput(fmt::format("{}: unit '{}' is stored as model '{}', the record says '{}' (nothing changed)",
                                     source, v.key, as_text(unit[1]), v.model));
        }
        unit_id = unit_ids.at(v.key);
        if (v.kind == "actuator_unit") {
          query(
              "INSERT INTO actuator_installations (record_row, airframe_id, unit_id, position, esc_node_id) "
              "VALUES (?, ?, ?, ?, ?) ON CONFLICT (record_row, unit_id) DO NOTHING",
              {SqlValue{record_row}, SqlValue{airframe_ids.at(v.airframe)}, unit_id, text(v.position),
               maybe(v.esc_node_id)});
        }
      }
      query(
          "INSERT INTO calibration_values (record_row, kind, key, sensor_model_id, unit_id, model, airframe, "
          "position, esc_node_id, quantity, value, unit, uncertainty, ci95_low, ci95_high, started_utc) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
          {SqlValue{record_row}, text(v.kind), text(v.key), sensor_model_id, unit_id, text(v.model), text(v.airframe),
           text(v.position), maybe(v.esc_node_id), text(v.quantity), SqlValue{v.value}, text(v.unit),
           maybe(v.uncertainty), maybe(v.ci95_low), maybe(v.ci95_high), text(p.started_utc)});
      query("INSERT INTO calibration_series (kind, key, quantity) VALUES (?, ?, ?) ON CONFLICT DO NOTHING",
            {text(v.kind), text(v.key), text(v.quantity)});
      query("INSERT INTO calibrated_by (kind, key, record_row) VALUES (?, ?, ?) ON CONFLICT DO NOTHING",
            {text(v.kind), text(v.key), SqlValue{record_row}});
      ++result.values_stored;
      if (std::find(result.keys.begin(), result.keys.end(), v.key) == result.keys.end()) {
        result.keys.push_back(v.key);
      }
      // An older record imported late joins the history without becoming the latest.
      if (previous.empty()) {
        result.superseded.push_back({v.key, v.quantity, v.value, std::nullopt, {}});
      } else if (as_text(previous[0][2]) <= p.started_utc) {
        result.superseded.push_back({v.key, v.quantity, v.value, as_double(previous[0][0]), as_text(previous[0][1])});
      }
    }
    if (before_commit) {
      before_commit();
    }
    commit();
  } catch (...) {
    rollback();
    throw;
  }
  return result;
}

std::vector<StoredValue> Store::values_where(const std::string& condition, const std::vector<SqlValue>& params) {
  const auto rows = query(
      "SELECT v.kind, v.key, v.model, v.airframe, v.position, v.esc_node_id, v.quantity, v.value, v.unit, "
      "v.uncertainty, v.ci95_low, v.ci95_high, r.record_id, r.procedure, r.procedure_version, b.name, g.serial, "
      "r.rig_firmware, r.software_version, r.conditions, r.outcome, r.simulated, r.started_utc, r.ended_utc, "
      "r.imported_utc FROM calibration_values v JOIN records r ON r.id = v.record_row "
      "JOIN benches b ON b.id = r.bench_id JOIN rigs g ON g.id = r.rig_id WHERE " +
          condition + " ORDER BY v.started_utc, v.record_row, v.id",
      params);
  std::vector<StoredValue> out;
  out.reserve(rows.size());
  for (const auto& row : rows) {
    StoredValue s;
    auto& v = s.value;
    v.kind = as_text(row[0]);
    v.key = as_text(row[1]);
    v.model = as_text(row[2]);
    v.airframe = as_text(row[3]);
    v.position = as_text(row[4]);
    v.esc_node_id = as_optional_int(row[5]);
    v.quantity = as_text(row[6]);
    v.value = as_double(row[7]);
    v.unit = as_text(row[8]);
    v.uncertainty = as_optional_double(row[9]);
    v.ci95_low = as_optional_double(row[10]);
    v.ci95_high = as_optional_double(row[11]);
    auto& p = s.provenance;
    p.record_id = as_text(row[12]);
    p.procedure = as_text(row[13]);
    p.procedure_version = as_text(row[14]);
    p.bench = as_text(row[15]);
    p.rig_serial = as_text(row[16]);
    p.rig_firmware = as_text(row[17]);
    p.software_version = as_text(row[18]);
    p.conditions = as_text(row[19]);
    p.outcome = as_text(row[20]);
    p.simulated = as_int(row[21]) != 0;
    p.started_utc = as_text(row[22]);
    p.ended_utc = as_text(row[23]);
    p.imported_utc = as_text(row[24]);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<StoredValue> Store::all_values() { return values_where("1 = 1", {}); }

std::vector<UnitSummary> Store::summaries(const std::string& condition, const std::vector<SqlValue>& params) {
  // In the database, each unit's answer an index range: its newest value (its installation) and
  // the newest model any value named (calibration_values_by_unit), how many records calibrated it
  // (calibrated_by). The keys come from the series list, not from a DISTINCT over every value. At
  // ten thousand records this reads a few entries per unit instead of every value.
  const std::string newest = "ORDER BY l.started_utc DESC, l.record_row DESC, l.id DESC LIMIT 1";
  const auto rows = query(
      "SELECT k.kind, k.key, COALESCE((SELECT l.model FROM calibration_values l WHERE l.key = k.key AND l.kind = "
      "k.kind AND l.model <> '' " +
          newest +
          "), ''), v.airframe, v.position, v.esc_node_id, (SELECT COUNT(*) FROM calibrated_by c WHERE c.key = "
          "k.key AND c.kind = k.kind), v.started_utc FROM (SELECT DISTINCT v.kind, v.key FROM calibration_series v "
          "WHERE " +
          condition +
          ") k JOIN calibration_values v ON v.id = (SELECT l.id FROM calibration_values l WHERE l.key = k.key AND "
          "l.kind = k.kind " +
          newest + ")",
      params);
  std::vector<UnitSummary> out;
  out.reserve(rows.size());
  for (const auto& row : rows) {
    UnitSummary u;
    u.kind = as_text(row[0]);
    u.key = as_text(row[1]);
    u.model = as_text(row[2]);
    u.airframe = as_text(row[3]);
    u.position = as_text(row[4]);
    u.esc_node_id = as_optional_int(row[5]);
    u.commissionings = static_cast<std::size_t>(as_int(row[6]));
    u.latest_utc = as_text(row[7]);
    out.push_back(std::move(u));
  }
  // Byte order, whatever the database's collation.
  std::sort(out.begin(), out.end(), [](const UnitSummary& a, const UnitSummary& b) {
    return std::tie(a.kind, a.key) < std::tie(b.kind, b.key);
  });
  return out;
}

std::vector<UnitSummary> Store::units() { return summaries("1 = 1", {}); }

namespace {
[[noreturn]] void unknown_key(const std::string& key, const std::vector<UnitSummary>& known) {
  std::vector<std::string> names;
  for (const auto& u : known) {
    names.push_back(u.key);
  }
  throw BadInput(
      fmt::format("unknown unit or model '{}' (known: {})", key,
                  names.empty() ? std::string("none, the store is empty") : fmt::format("{}", fmt::join(names, ", "))));
}
}  // namespace

UnitCalibration Store::show(const std::string& key) {
  const auto values = values_where("v.key = ?", {text(key)});
  const auto summary = summaries("v.key = ?", {text(key)});
  if (values.empty() || summary.empty()) {
    unknown_key(key, units());
  }
  UnitCalibration out;
  out.unit = summary.front();
  std::map<std::string, std::size_t> latest;  // quantity -> index in out.latest
  for (const auto& s : values) {
    const auto found = latest.find(s.value.quantity);
    if (found == latest.end()) {
      latest[s.value.quantity] = out.latest.size();
      out.latest.push_back(s);
    } else {
      out.latest[found->second] = s;
    }
  }
  return out;
}

std::optional<StoredValue> Store::latest_value(const std::string& kind, const std::string& key,
                                               const std::string& quantity) {
  auto values = values_where("v.kind = ? AND v.key = ? AND v.quantity = ?", {text(kind), text(key), text(quantity)});
  if (values.empty()) {
    return std::nullopt;
  }
  return std::move(values.back());  // ordered by the record's start: the last is the latest
}

std::vector<Commissioning> Store::commissionings(const std::vector<StoredValue>& values) {
  std::vector<Commissioning> out;
  std::map<std::pair<std::string, std::string>, double> previous;  // (key, quantity) -> value
  for (const auto& s : values) {
    if (out.empty() || out.back().provenance.record_id != s.provenance.record_id) {
      out.push_back({s.provenance, {}});
    }
    Commissioning::Change change{s.value, std::nullopt, std::nullopt, std::nullopt};
    const auto k = std::make_pair(s.value.key, s.value.quantity);
    if (const auto it = previous.find(k); it != previous.end()) {
      change.previous = it->second;
      change.delta = s.value.value - it->second;
      if (it->second != 0.0) {
        change.relative = *change.delta / std::fabs(it->second);
      }
    }
    previous[k] = s.value.value;
    out.back().values.push_back(std::move(change));
  }
  return out;
}

std::vector<Commissioning> Store::history(const std::string& key) {
  const auto values = values_where("v.key = ?", {text(key)});
  if (values.empty()) {
    unknown_key(key, units());
  }
  return commissionings(values);
}

std::vector<DriftFlag> Store::drift(const DriftTolerance& tolerance) {
  for (const double t : {tolerance.relative, tolerance.population}) {
    if (!(t > 0) || !std::isfinite(t)) {
      throw BadInput(fmt::format("drift tolerance: got {}, expected a fraction > 0", t));
    }
  }
  // Latest and previous value of every (key, quantity), in the order of their records' start.
  struct Series {
    const StoredValue* latest = nullptr;
    const StoredValue* previous = nullptr;
  };
  // Each series' newest and second newest value (rank 0 and 1) from its index range
  // (calibration_values_by_series). PostgreSQL reads both in one backward scan per series (LATERAL
  // ... LIMIT 2), and looks each record up once for all the series it calibrated (Memoize): 70 ms
  // instead of 118 at 10,000 records in a fresh connection. SQLite, without LATERAL, looks each up
  // with an equality against a scalar subquery (an IN over a LIMIT 2 subquery would be re-evaluated
  // for every value row).
  const std::string order = "ORDER BY l.started_utc DESC, l.record_row DESC, l.id DESC";
  const std::string all_series = "(SELECT DISTINCT key, quantity FROM calibration_series) s";
  const auto newest = [&](int offset) {
    return fmt::format(
        "SELECT {0}, v.kind, v.key, v.model, v.quantity, v.value, v.unit, v.uncertainty, r.record_id FROM {1} JOIN "
        "calibration_values v ON v.id = (SELECT l.id FROM calibration_values l WHERE l.key = s.key AND l.quantity = "
        "s.quantity {2} LIMIT 1 OFFSET {0}) JOIN records r ON r.id = v.record_row",
        offset, all_series, order);
  };
  const std::string latest_two =
      has_lateral_joins()
          ? fmt::format(
                "SELECT v.rank, v.kind, v.key, v.model, v.quantity, v.value, v.unit, v.uncertainty, "
                "r.record_id FROM {0} CROSS JOIN LATERAL (SELECT row_number() OVER ({1}) - 1 AS rank, l.kind, "
                "l.key, l.model, l.quantity, l.value, l.unit, l.uncertainty, l.record_row FROM "
                "calibration_values l WHERE l.key = s.key AND l.quantity = s.quantity {1} LIMIT 2) v JOIN "
                "records r ON r.id = v.record_row",
                all_series, order)
          : newest(0) + " UNION ALL " + newest(1);
  const auto rows = query(latest_two, {});
  std::vector<StoredValue> values(rows.size());
  std::map<std::pair<std::string, std::string>, Series> series;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    auto& v = values[i].value;
    v.kind = as_text(row[1]);
    v.key = as_text(row[2]);
    v.model = as_text(row[3]);
    v.quantity = as_text(row[4]);
    v.value = as_double(row[5]);
    v.unit = as_text(row[6]);
    v.uncertainty = as_optional_double(row[7]);
    values[i].provenance.record_id = as_text(row[8]);
    auto& x = series[{v.key, v.quantity}];
    (as_int(row[0]) == 0 ? x.latest : x.previous) = &values[i];
  }
  std::vector<DriftFlag> flags;
  auto flag = [&](const StoredValue& s, const std::string& against, double reference, std::optional<double> sigmas) {
    const double limit = against == "population" ? tolerance.population : tolerance.relative;
    if (reference == 0.0) {
      return;  // no scale to judge a relative change against
    }
    const double relative = (s.value.value - reference) / std::fabs(reference);
    if (std::fabs(relative) > limit) {
      flags.push_back({s.value.kind, s.value.key, s.value.model, s.value.quantity, s.value.unit, s.value.value, against,
                       reference, relative, sigmas, s.provenance.record_id});
    }
  };
  for (const auto& [k, x] : series) {
    if (x.previous != nullptr) {
      std::optional<double> sigmas;
      if (x.latest->value.uncertainty && x.previous->value.uncertainty) {
        const double u = std::hypot(*x.latest->value.uncertainty, *x.previous->value.uncertainty);
        if (u > 0) {
          sigmas = std::fabs(x.latest->value.value - x.previous->value.value) / u;
        }
      }
      flag(*x.latest, "previous", x.previous->value.value, sigmas);
    }
  }
  // A unit's model population: the latest values of the model's other units.
  std::map<std::pair<std::string, std::string>, std::vector<const StoredValue*>> population;
  for (const auto& [k, x] : series) {
    if (x.latest->value.kind != "sensor_model" && !x.latest->value.model.empty()) {
      population[{x.latest->value.model, x.latest->value.quantity}].push_back(x.latest);
    }
  }
  for (const auto& [k, members] : population) {
    if (members.size() < std::max<std::size_t>(tolerance.min_population, 2)) {
      continue;
    }
    // Each member's place among the sorted values, flagged in the members' own order.
    std::vector<std::size_t> by_value(members.size());
    std::iota(by_value.begin(), by_value.end(), std::size_t{0});
    std::sort(by_value.begin(), by_value.end(),
              [&](std::size_t a, std::size_t b) { return members[a]->value.value < members[b]->value.value; });
    std::vector<double> sorted(members.size());
    std::vector<std::size_t> place(members.size());
    for (std::size_t j = 0; j < by_value.size(); ++j) {
      sorted[j] = members[by_value[j]]->value.value;
      place[by_value[j]] = j;
    }
    for (std::size_t i = 0; i < members.size(); ++i) {
      flag(*members[i], "population", median_without(sorted, place[i]), std::nullopt);
    }
  }
  return flags;
}

std::vector<nlohmann::json> Store::all_records() {
  std::vector<nlohmann::json> out;
  // One document at a time: a large store's records never sit in memory compressed and parsed at once.
  for (const auto& row : query("SELECT record_id FROM records ORDER BY id", {})) {
    out.push_back(record_json(as_text(row[0])));
  }
  return out;
}

std::string Store::record_text(const std::string& record_id) {
  const auto rows = query(
      "SELECT d.encoding, d.text_bytes, d.body FROM record_documents d JOIN records r ON r.id = d.record_row "
      "WHERE r.record_id = ?",
      {text(record_id)});
  if (rows.empty()) {
    throw BadInput(fmt::format("unknown record '{}'", record_id));
  }
  const std::string what = "record " + record_id;
  if (as_text(rows[0][0]) != kZstdJson) {
    throw StoreError(fmt::format("calibration store: {}: unknown document encoding '{}'", what, as_text(rows[0][0])));
  }
  return decompress_record_text(as_bytes(rows[0][2]), static_cast<std::size_t>(as_int(rows[0][1])), what);
}

nlohmann::json Store::record_json(const std::string& record_id) {
  const std::string body = record_text(record_id);
  try {
    return nlohmann::json::parse(body);
  } catch (const nlohmann::json::parse_error& e) {
    throw StoreError(
        fmt::format("calibration store: record {}: the stored document is not JSON: {}", record_id, e.what()));
  }
}

nlohmann::json to_json(const StoredValue& s) {
  const auto& v = s.value;
  const auto& p = s.provenance;
  nlohmann::json j = {{"kind", v.kind},
                      {"key", v.key},
                      {"model", v.model},
                      {"airframe", v.airframe},
                      {"position", v.position},
                      {"esc_node_id", v.esc_node_id ? nlohmann::json(*v.esc_node_id) : nlohmann::json()},
                      {"quantity", v.quantity},
                      {"value", v.value},
                      {"unit", v.unit},
                      {"uncertainty", optional_json(v.uncertainty)},
                      {"ci95_low", optional_json(v.ci95_low)},
                      {"ci95_high", optional_json(v.ci95_high)}};
  j["provenance"] = {{"record_id", p.record_id},
                     {"procedure", p.procedure},
                     {"procedure_version", p.procedure_version},
                     {"bench", p.bench},
                     {"rig_serial", p.rig_serial},
                     {"rig_firmware", p.rig_firmware},
                     {"software_version", p.software_version},
                     {"conditions", p.conditions},
                     {"outcome", p.outcome},
                     {"simulated", p.simulated},
                     {"started_utc", p.started_utc},
                     {"ended_utc", p.ended_utc},
                     {"imported_utc", p.imported_utc}};
  return j;
}

nlohmann::json to_json(const UnitSummary& u) {
  return {{"kind", u.kind},
          {"key", u.key},
          {"model", u.model},
          {"airframe", u.airframe},
          {"position", u.position},
          {"esc_node_id", u.esc_node_id ? nlohmann::json(*u.esc_node_id) : nlohmann::json()},
          {"commissionings", u.commissionings},
          {"latest_utc", u.latest_utc}};
}

nlohmann::json to_json(const UnitCalibration& c) {
  nlohmann::json latest = nlohmann::json::array();
  for (const auto& s : c.latest) {
    latest.push_back(to_json(s));
  }
  return {{"unit", to_json(c.unit)}, {"latest", latest}};
}

nlohmann::json to_json(const Commissioning& c) {
  nlohmann::json values = nlohmann::json::array();
  for (const auto& ch : c.values) {
    values.push_back({{"quantity", ch.value.quantity},
                      {"value", ch.value.value},
                      {"unit", ch.value.unit},
                      {"uncertainty", optional_json(ch.value.uncertainty)},
                      {"previous", optional_json(ch.previous)},
                      {"delta", optional_json(ch.delta)},
                      {"relative", optional_json(ch.relative)}});
  }
  const auto& p = c.provenance;
  return {{"record_id", p.record_id},     {"procedure", p.procedure},       {"bench", p.bench},
          {"rig_serial", p.rig_serial},   {"conditions", p.conditions},     {"software_version", p.software_version},
          {"started_utc", p.started_utc}, {"imported_utc", p.imported_utc}, {"values", values}};
}

nlohmann::json to_json(const DriftFlag& f) {
  return {{"kind", f.kind},          {"key", f.key},
          {"model", f.model},        {"quantity", f.quantity},
          {"unit", f.unit},          {"value", f.value},
          {"against", f.against},    {"reference", f.reference},
          {"relative", f.relative},  {"sigmas", optional_json(f.sigmas)},
          {"record_id", f.record_id}};
}

nlohmann::json to_json(const ImportResult& r) {
  nlohmann::json superseded = nlohmann::json::array();
  for (const auto& s : r.superseded) {
    superseded.push_back({{"key", s.key},
                          {"quantity", s.quantity},
                          {"value", s.value},
                          {"previous", optional_json(s.previous)},
                          {"previous_record_id", s.previous_record_id}});
  }
  return {{"record_id", r.record_id},
          {"procedure", r.procedure},
          {"values_stored", r.values_stored},
          {"keys", r.keys},
          {"superseded", superseded}};
}

}  // namespace timerig::calibration
