#pragma once
// The calibration store: per-model sensor results, per-unit actuator constants and per-rig values,
// each with its uncertainty and the record it came from. Two backends behind one interface: SQLite
// (the embedded default) and PostgreSQL (a lab where many benches share one store), chosen by URL:
//
//   auto store = calibration::open_store("sqlite:///var/lib/timerig/calibration.sqlite");
//   auto result = store->import_record(record.to_json());   // one transaction, append-only
//
// The store never updates or deletes what it holds: a new commissioning of a unit adds rows that
// supersede the previous ones, and the history stays queryable.
//
// Errors: a record, URL or query the user can fix throws timerig::BadInput (exit 2); a database that
// cannot be opened, is corrupt, is newer than this binary, or fails mid-write throws StoreError, a
// timerig::DeviceError (exit 3). Either way nothing was written.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "core/record/calibration_value.hpp"

namespace timerig::calibration {

/// The database could not be opened, read or written (I/O, corruption, schema too new).
class StoreError : public DeviceError {
 public:
  explicit StoreError(const std::string& what) : DeviceError(what) {}
};

/// The schema version this binary creates and understands. A database with a newer one is refused.
inline constexpr int kSchemaVersion = 4;

/// One value of `results.calibration` (schema `$defs/calibration_value`): the type a procedure
/// writes is the type the store reads back.
using CalibrationValue = record::CalibrationValue;

/// Where a stored value came from.
struct RecordProvenance {
  std::string record_id;
  std::string procedure;
  std::string procedure_version;
  std::string bench;
  std::string rig_serial;
  std::string rig_firmware;
  std::string software_version;
  std::string conditions;
  std::string outcome;
  bool simulated = false;
  std::string started_utc;
  std::string ended_utc;
  std::string imported_utc;  ///< stamped by the database's clock at import
};

struct StoredValue {
  CalibrationValue value;
  RecordProvenance provenance;
};

/// What `import_record` did. Stable: procedures log it and tests assert on it.
struct ImportResult {
  std::string record_id;
  std::string procedure;
  std::size_t values_stored = 0;
  /// Distinct keys (unit serials, model names) that received a calibration, in record order.
  std::vector<std::string> keys;
  /// Values that became the latest for their key and quantity, with the one they supersede.
  struct Supersession {
    std::string key;
    std::string quantity;
    double value = 0.0;
    std::optional<double> previous;  ///< empty for a first commissioning
    std::string previous_record_id;
  };
  std::vector<Supersession> superseded;
  /// Transactions it took: more than one when another writer's lock, a deadlock or a
  /// serialization failure made the store roll back and try again.
  std::size_t attempts = 1;
};

/// A calibrated thing: a sensor model, an actuator unit or a rig unit.
struct UnitSummary {
  std::string kind;
  std::string key;
  std::string model;
  std::string airframe;  ///< of the latest commissioning (actuator units)
  std::string position;
  std::optional<std::int64_t> esc_node_id;
  std::size_t commissionings = 0;  ///< records that calibrated it
  std::string latest_utc;
};

struct UnitCalibration {
  UnitSummary unit;
  std::vector<StoredValue> latest;  ///< the latest value of each quantity
};

/// One record's values for a unit, each with its change from the same quantity's previous value.
struct Commissioning {
  RecordProvenance provenance;
  struct Change {
    CalibrationValue value;
    std::optional<double> previous;
    std::optional<double> delta;     ///< value - previous
    std::optional<double> relative;  ///< delta / |previous|
  };
  std::vector<Change> values;
};

struct DriftTolerance {
  double relative = 0.15;  ///< flag a change from the unit's previous value larger than this fraction
  /// Flag a unit further than this fraction from the median of its model's other units. Wider than
  /// `relative`: units of one model differ, which is why they are calibrated one by one.
  double population = 0.30;
  std::size_t min_population = 3;  ///< units of a model needed before comparing against it
};

/// A unit whose latest value moved more than the tolerance from a reference.
struct DriftFlag {
  std::string kind;
  std::string key;
  std::string model;
  std::string quantity;
  std::string unit;
  double value = 0.0;
  std::string against;  ///< "previous" (its own last commissioning) or "population" (model median)
  double reference = 0.0;
  double relative = 0.0;         ///< (value - reference) / |reference|
  std::optional<double> sigmas;  ///< |value - reference| over the combined uncertainty, when known
  std::string record_id;
};

/// Called inside an import's transaction after every row is written and before the commit. Lets a
/// caller watch an import that is still uncommitted (the crash tests kill the process there).
using BeforeCommit = std::function<void()>;

struct CheckedRecord;  // calibration/record_check.hpp

class Store {
 public:
  virtual ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  /// Stores a record (the JSON of record::Record) and its `results.calibration` values in one
  /// transaction. Throws BadInput, changing nothing, for a record that fails the schema checks or
  /// whose record_id is already stored.
  ImportResult import_record(const nlohmann::json& record, const BeforeCommit& before_commit = {});

  [[nodiscard]] std::vector<UnitSummary> units();
  /// Latest calibration of a key (unit serial or model name); BadInput when the key is unknown.
  [[nodiscard]] UnitCalibration show(const std::string& key);
  /// The latest stored value of one quantity of a key of one kind (e.g. an ESC model's
  /// telemetry_delay_ms), with the record it came from; nothing when none is stored.
  [[nodiscard]] std::optional<StoredValue> latest_value(const std::string& kind, const std::string& key,
                                                        const std::string& quantity);
  /// Every commissioning of a key, oldest first; BadInput when the key is unknown.
  [[nodiscard]] std::vector<Commissioning> history(const std::string& key);
  [[nodiscard]] std::vector<DriftFlag> drift(const DriftTolerance& tolerance);
  /// Every stored value with its provenance, oldest first.
  [[nodiscard]] std::vector<StoredValue> all_values();
  /// The full JSON of every stored record, in import order.
  [[nodiscard]] std::vector<nlohmann::json> all_records();
  /// The full JSON of a stored record; BadInput when unknown.
  [[nodiscard]] nlohmann::json record_json(const std::string& record_id);
  /// The record's JSON text exactly as it was imported (record.dump()); BadInput when unknown.
  [[nodiscard]] std::string record_text(const std::string& record_id);
  [[nodiscard]] bool contains_record(const std::string& record_id);
  [[nodiscard]] std::size_t record_count();
  [[nodiscard]] std::size_t value_count();
  [[nodiscard]] int schema_version();
  /// The backend: "sqlite" or "postgresql".
  [[nodiscard]] virtual std::string backend() const = 0;

  // The SQL layer the backends implement. Statements use '?' placeholders.
  /// Bytes for a BLOB (SQLite) or bytea (PostgreSQL) column.
  struct Blob {
    std::string bytes;
  };
  using SqlValue = std::variant<std::monostate, std::int64_t, double, std::string, Blob>;
  using SqlRow = std::vector<SqlValue>;

 protected:
  Store() = default;
  /// Creates or upgrades the schema (up to `version`) in one transaction; refuses a newer schema.
  /// Called by open_store.
  void migrate(int version = kSchemaVersion);

  virtual void execute_script(const std::string& sql) = 0;
  virtual std::vector<SqlRow> query(const std::string& sql, const std::vector<SqlValue>& params) = 0;
  /// Starts a write transaction that serializes against other writers.
  virtual void begin_write() = 0;
  /// Inside a write transaction: holds off other processes migrating the same database.
  virtual void lock_schema() {}
  virtual void commit() = 0;
  virtual void rollback() noexcept = 0;
  /// The dialect's spelling of "{id}" (auto primary key), "{real}" and "{now}" (the database's UTC
  /// clock as ISO 8601 text) in a statement.
  [[nodiscard]] virtual std::string ddl(const std::string& text) const = 0;
  /// DDL that makes a table append-only (updates and deletes fail).
  [[nodiscard]] virtual std::string append_only_ddl(const std::string& table) const = 0;
  /// DDL that removes what append_only_ddl added (a migration rewriting the table's rows).
  [[nodiscard]] virtual std::string drop_append_only_ddl(const std::string& table) const = 0;
  /// True when the exception came from a unique constraint.
  [[nodiscard]] virtual bool is_unique_violation(const StoreError& e) const = 0;
  /// True when the transaction failed only because of other writers (a lock not granted in time, a
  /// deadlock, a serialization failure): rolled back, it may simply be run again.
  [[nodiscard]] virtual bool is_transient(const StoreError& e) const = 0;
  /// Gives the space of rows a migration moved back to the file system (outside any transaction).
  virtual void reclaim_space() {}
  /// True when the dialect has LATERAL joins (PostgreSQL; SQLite has none).
  [[nodiscard]] virtual bool has_lateral_joins() const { return false; }

  friend std::unique_ptr<Store> open_store_at(const std::string& url, int version);

 private:
  ImportResult import_checked(const CheckedRecord& checked, const std::string& source, std::size_t text_bytes,
                              const SqlValue& document, const BeforeCommit& before_commit);
  std::vector<StoredValue> values_where(const std::string& condition, const std::vector<SqlValue>& params);
  std::vector<UnitSummary> summaries(const std::string& condition, const std::vector<SqlValue>& params);
  std::vector<Commissioning> commissionings(const std::vector<StoredValue>& values);
};

/// Opens (creating and migrating when needed) the store a URL names:
///   sqlite:///absolute/path/file.sqlite, sqlite://relative/path.sqlite
///   postgresql://user@host[:port]/db (also postgres://); the password comes from PGPASSWORD or
///   ~/.pgpass, never from the URL (rejected with BadInput).
std::unique_ptr<Store> open_store(const std::string& url);

/// sqlite://$XDG_DATA_HOME/timerig/calibration.sqlite, falling back to ~/.local/share.
std::string default_store_url();

/// The JSON forms the CLI prints with --json.
nlohmann::json to_json(const StoredValue& v);
nlohmann::json to_json(const UnitSummary& u);
nlohmann::json to_json(const UnitCalibration& c);
nlohmann::json to_json(const Commissioning& c);
nlohmann::json to_json(const DriftFlag& f);
nlohmann::json to_json(const ImportResult& r);

}  // namespace timerig::calibration
