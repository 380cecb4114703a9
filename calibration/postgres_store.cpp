// The lab backend: PostgreSQL through libpq. Statements go as parameters (PQexecParams: text, and
// bytes in binary), so no value is ever spliced into SQL; transactions are READ COMMITTED, and
// concurrent writers meet only on the unique names, where INSERT ... ON CONFLICT DO NOTHING makes
// the later one wait. A transaction that still fails on another writer (a deadlock, a
// serialization failure, a lock not granted) is rolled back and retried by the store.

#include <libpq-fe.h>

#include <cstdlib>

#include <fmt/format.h>

#include "calibration/backends.hpp"

namespace timerig::calibration {

namespace {

// Type OIDs of the result columns the store reads (pg_type.h, stable across releases).
constexpr Oid kBoolOid = 16;
constexpr Oid kByteaOid = 17;
constexpr Oid kInt8Oid = 20;
constexpr Oid kInt2Oid = 21;
constexpr Oid kInt4Oid = 23;
constexpr Oid kFloat4Oid = 700;
constexpr Oid kFloat8Oid = 701;
constexpr Oid kNumericOid = 1700;

// Any key serializing schema migrations between processes; the value only has to be ours.
constexpr long long kMigrationLockKey = 0x74696d6572696700LL;  // "timerig\0"

class PostgresError : public StoreError {
 public:
  PostgresError(const std::string& what, std::string sqlstate) : StoreError(what), sqlstate_(std::move(sqlstate)) {}
  [[nodiscard]] const std::string& sqlstate() const { return sqlstate_; }

 private:
  std::string sqlstate_;
};

void ignore_notice(void* /*arg*/, const char* /*message*/) {}

class PostgresStore final : public Store {
 public:
  explicit PostgresStore(const std::string& uri) {
    conn_ = PQconnectdb(uri.c_str());
    if (conn_ == nullptr || PQstatus(conn_) != CONNECTION_OK) {
      const std::string message = conn_ != nullptr ? PQerrorMessage(conn_) : "out of memory";
      PQfinish(conn_);
      conn_ = nullptr;
      throw StoreError(fmt::format("calibration store {}: cannot connect: {}", uri, trim(message)));
    }
    where_ = fmt::format("postgresql://{}@{}:{}/{}", PQuser(conn_), PQhost(conn_), PQport(conn_), PQdb(conn_));
    // CREATE TABLE IF NOT EXISTS and friends talk on the notice channel; errors still arrive.
    PQsetNoticeProcessor(conn_, ignore_notice, nullptr);
    execute_script("SET client_min_messages = warning");
  }

  ~PostgresStore() override { PQfinish(conn_); }
  PostgresStore(const PostgresStore&) = delete;
  PostgresStore& operator=(const PostgresStore&) = delete;

  [[nodiscard]] std::string backend() const override { return "postgresql"; }
  [[nodiscard]] bool has_lateral_joins() const override { return true; }

 protected:
  void execute_script(const std::string& sql) override {
    const Result res(PQexec(conn_, sql.c_str()));
    check(res.get());
  }

  std::vector<SqlRow> query(const std::string& sql, const std::vector<SqlValue>& params) override {
    std::vector<std::string> texts(params.size());
    std::vector<const char*> values(params.size(), nullptr);
    std::vector<int> lengths(params.size(), 0);
    std::vector<int> formats(params.size(), 0);
    for (std::size_t i = 0; i < params.size(); ++i) {
      const auto& p = params[i];
      if (const auto* b = std::get_if<Blob>(&p)) {
        values[i] = b->bytes.data();
        lengths[i] = static_cast<int>(b->bytes.size());
        formats[i] = 1;  // binary: the bytes as they are
        continue;
      }
      if (const auto* n = std::get_if<std::int64_t>(&p)) {
        texts[i] = std::to_string(*n);
      } else if (const auto* d = std::get_if<double>(&p)) {
        texts[i] = fmt::format("{}", *d);  // shortest text that reads back to the same double
      } else if (const auto* s = std::get_if<std::string>(&p)) {
        texts[i] = *s;
      } else {
        continue;  // SQL NULL
      }
      values[i] = texts[i].c_str();
    }
    const std::string numbered = numbered_placeholders(sql);
    const Result res(PQexecParams(conn_, numbered.c_str(), static_cast<int>(params.size()), nullptr, values.data(),
                                  lengths.data(), formats.data(), 0));
    check(res.get());
    std::vector<SqlRow> rows;
    const int n_rows = PQntuples(res.get());
    const int n_cols = PQnfields(res.get());
    rows.reserve(static_cast<std::size_t>(n_rows));
    for (int r = 0; r < n_rows; ++r) {
      SqlRow row;
      row.reserve(static_cast<std::size_t>(n_cols));
      for (int c = 0; c < n_cols; ++c) {
        if (PQgetisnull(res.get(), r, c) != 0) {
          row.emplace_back(std::monostate{});
          continue;
        }
        const char* v = PQgetvalue(res.get(), r, c);
        switch (PQftype(res.get(), c)) {
          case kInt2Oid:
          case kInt4Oid:
          case kInt8Oid:
            row.emplace_back(static_cast<std::int64_t>(std::strtoll(v, nullptr, 10)));
            break;
          case kFloat4Oid:
          case kFloat8Oid:
          case kNumericOid:
            row.emplace_back(std::strtod(v, nullptr));
            break;
          case kBoolOid:
            row.emplace_back(std::int64_t{v[0] == 't'});
            break;
          case kByteaOid:
            row.emplace_back(unescape_bytea(v));
            break;
          default:
            row.emplace_back(std::string(v, static_cast<std::size_t>(PQgetlength(res.get(), r, c))));
        }
      }
      rows.push_back(std::move(row));
    }
    return rows;
  }

  void begin_write() override { execute_script("BEGIN"); }
  void commit() override { execute_script("COMMIT"); }
  void rollback() noexcept override {
    if (PQtransactionStatus(conn_) != PQTRANS_IDLE) {
      PQclear(PQexec(conn_, "ROLLBACK"));
    }
  }
  void lock_schema() override { query(fmt::format("SELECT pg_advisory_xact_lock({})", kMigrationLockKey), {}); }

  [[nodiscard]] std::string ddl(const std::string& text) const override {
    return expand_ddl(text, {"BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY", "DOUBLE PRECISION", "BYTEA",
                             "to_char(clock_timestamp() AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')"});
  }

  [[nodiscard]] std::string append_only_ddl(const std::string& table) const override {
    return fmt::format(
        "CREATE OR REPLACE FUNCTION timerig_append_only() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN "
        "RAISE EXCEPTION '% is append-only', TG_TABLE_NAME; END $$;"
        "CREATE TRIGGER {0}_append_only BEFORE UPDATE OR DELETE ON {0} FOR EACH ROW "
        "EXECUTE FUNCTION timerig_append_only();"
        "CREATE TRIGGER {0}_no_truncate BEFORE TRUNCATE ON {0} FOR EACH STATEMENT "
        "EXECUTE FUNCTION timerig_append_only();",
        table);
  }

  [[nodiscard]] std::string drop_append_only_ddl(const std::string& table) const override {
    return fmt::format("DROP TRIGGER IF EXISTS {0}_append_only ON {0}; DROP TRIGGER IF EXISTS {0}_no_truncate ON {0};",
                       table);
  }

  [[nodiscard]] bool is_unique_violation(const StoreError& e) const override {
    const auto* p = dynamic_cast<const PostgresError*>(&e);
    return p != nullptr && p->sqlstate() == "23505";
  }

  [[nodiscard]] bool is_transient(const StoreError& e) const override {
    // serialization_failure, deadlock_detected, lock_not_available (PostgreSQL's errcodes).
    const auto* p = dynamic_cast<const PostgresError*>(&e);
    return p != nullptr && (p->sqlstate() == "40001" || p->sqlstate() == "40P01" || p->sqlstate() == "55P03");
  }

 private:
  struct ResultDeleter {
    void operator()(PGresult* r) const { PQclear(r); }
  };
  using Result = std::unique_ptr<PGresult, ResultDeleter>;

  /// A bytea column in text format ("\\x" and hex digits).
  static Blob unescape_bytea(const char* text) {
    std::size_t n = 0;
    unsigned char* bytes = PQunescapeBytea(reinterpret_cast<const unsigned char*>(text), &n);
    if (bytes == nullptr) {
      throw StoreError("calibration store: out of memory reading a bytea column");
    }
    Blob b{std::string(reinterpret_cast<const char*>(bytes), n)};
    PQfreemem(bytes);
    return b;
  }

  static std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) {
      s.pop_back();
    }
    return s;
  }

  void check(const PGresult* res) const {
    const ExecStatusType status = res == nullptr ? PGRES_FATAL_ERROR : PQresultStatus(res);
    if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) {
      return;
    }
    const char* state = res != nullptr ? PQresultErrorField(res, PG_DIAG_SQLSTATE) : nullptr;
    const std::string message = res != nullptr ? PQresultErrorMessage(res) : PQerrorMessage(conn_);
    throw PostgresError(fmt::format("calibration store {}: {}", where_, trim(message)), state != nullptr ? state : "");
  }

  PGconn* conn_ = nullptr;
  std::string where_;
};

}  // namespace

std::unique_ptr<Store> make_postgres_store(const std::string& uri) { return std::make_unique<PostgresStore>(uri); }

}  // namespace timerig::calibration
