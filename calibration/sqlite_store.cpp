// The embedded backend: one SQLite file in WAL mode (readers never block the writer), a busy
// timeout so that concurrent writers queue instead of failing (and a transaction that still finds
// the file locked is retried by the store), foreign keys enforced, and BEGIN IMMEDIATE so that a
// write transaction takes the write lock before it reads.

#include <sqlite3.h>

#include <filesystem>

#include <fmt/format.h>

#include "calibration/backends.hpp"

namespace timerig::calibration {

namespace {

// How long one statement waits for another writer's lock. A writer that waited this long rolls
// back and the store tries its transaction again, with a pause and a bound (Store::import_record).
constexpr int kBusyTimeoutMs = 2000;

class SqliteError : public StoreError {
 public:
  SqliteError(const std::string& what, int code) : StoreError(what), code_(code) {}
  [[nodiscard]] int code() const { return code_; }

 private:
  int code_;
};

class SqliteStore final : public Store {
 public:
  explicit SqliteStore(std::string path) : path_(std::move(path)) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const bool existed = fs::exists(path_, ec);
    if (existed && fs::is_regular_file(path_, ec) && fs::file_size(path_, ec) == 0) {
      // SQLite would take an empty file for a new database; here it is far more likely a store
      // that was truncated, and starting it over would hide the loss.
      throw StoreError(fmt::format(
          "calibration store {}: the file exists but is empty (truncated?); move it away to start a new store", path_));
    }
    if (!existed) {
      const fs::path parent = fs::path(path_).parent_path();
      if (!parent.empty()) {
        fs::create_directories(parent, ec);
        if (ec) {
          throw StoreError(
              fmt::format("calibration store {}: cannot create {}: {}", path_, parent.string(), ec.message()));
        }
      }
    }
    const int rc = sqlite3_open_v2(path_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
    if (rc != SQLITE_OK) {
      const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      db_ = nullptr;
      throw StoreError(fmt::format("calibration store {}: cannot open: {}", path_, message));
    }
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, kBusyTimeoutMs);
    // An existing file is checked before this connection first writes to it (begin_write), not
    // here: the check reads every page (0.15 s at 10,000 records) and a query needs none of it,
    // since a read that meets a damaged page fails with SQLITE_CORRUPT, reported as below.
    unchecked_ = existed;
    try {
      execute_script("PRAGMA foreign_keys = ON; PRAGMA synchronous = FULL;");
      // Switching a file to WAL writes its header, so a file that is not in WAL mode yet is
      // checked first.
      if (existed && journal_mode() != "wal") {
        check_integrity();
      }
      const auto mode = query("PRAGMA journal_mode = WAL", {});
      if (mode.empty() || std::get<std::string>(mode[0][0]) != "wal") {
        throw StoreError(fmt::format("calibration store {}: cannot switch to WAL mode", path_));
      }
    } catch (...) {
      sqlite3_close(db_);
      db_ = nullptr;
      throw;
    }
  }

  ~SqliteStore() override { sqlite3_close(db_); }
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  [[nodiscard]] std::string backend() const override { return "sqlite"; }

 protected:
  void execute_script(const std::string& sql) override {
    char* message = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
    if (rc != SQLITE_OK) {
      const std::string text = message != nullptr ? message : sqlite3_errstr(rc);
      sqlite3_free(message);
      fail(text, sqlite3_extended_errcode(db_));
    }
  }

  std::vector<SqlRow> query(const std::string& sql, const std::vector<SqlValue>& params) override {
    sqlite3_stmt* raw = nullptr;
    check(sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &raw, nullptr));
    const std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)> stmt(raw, sqlite3_finalize);
    for (std::size_t i = 0; i < params.size(); ++i) {
      const int index = static_cast<int>(i) + 1;
      const auto& p = params[i];
      if (const auto* n = std::get_if<std::int64_t>(&p)) {
        check(sqlite3_bind_int64(raw, index, *n));
      } else if (const auto* d = std::get_if<double>(&p)) {
        check(sqlite3_bind_double(raw, index, *d));
      } else if (const auto* s = std::get_if<std::string>(&p)) {
        check(sqlite3_bind_text(raw, index, s->data(), static_cast<int>(s->size()), SQLITE_TRANSIENT));
      } else if (const auto* b = std::get_if<Blob>(&p)) {
        check(sqlite3_bind_blob64(raw, index, b->bytes.data(), b->bytes.size(), SQLITE_TRANSIENT));
      } else {
        check(sqlite3_bind_null(raw, index));
      }
    }
    std::vector<SqlRow> rows;
    for (;;) {
      const int rc = sqlite3_step(raw);
      if (rc == SQLITE_DONE) {
        break;
      }
      if (rc != SQLITE_ROW) {
        check(rc);
      }
      const int columns = sqlite3_column_count(raw);
      SqlRow row;
      row.reserve(static_cast<std::size_t>(columns));
      for (int c = 0; c < columns; ++c) {
        switch (sqlite3_column_type(raw, c)) {
          case SQLITE_INTEGER:
            row.emplace_back(static_cast<std::int64_t>(sqlite3_column_int64(raw, c)));
            break;
          case SQLITE_FLOAT:
            row.emplace_back(sqlite3_column_double(raw, c));
            break;
          case SQLITE_NULL:
            row.emplace_back(std::monostate{});
            break;
          case SQLITE_BLOB: {
            const auto* bytes = static_cast<const char*>(sqlite3_column_blob(raw, c));
            const auto size = static_cast<std::size_t>(sqlite3_column_bytes(raw, c));
            row.emplace_back(Blob{bytes != nullptr ? std::string(bytes, size) : std::string()});
            break;
          }
          default: {
            const auto* bytes = reinterpret_cast<const char*>(sqlite3_column_text(raw, c));
            row.emplace_back(std::string(bytes, static_cast<std::size_t>(sqlite3_column_bytes(raw, c))));
          }
        }
      }
      rows.push_back(std::move(row));
    }
    return rows;
  }

  void begin_write() override {
    if (unchecked_) {
      check_integrity();
    }
    execute_script("BEGIN IMMEDIATE");
  }
  void commit() override { execute_script("COMMIT"); }
  void rollback() noexcept override {
    if (sqlite3_get_autocommit(db_) == 0) {
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    }
  }

  [[nodiscard]] std::string ddl(const std::string& text) const override {
    return expand_ddl(text, {"INTEGER PRIMARY KEY", "REAL", "BLOB", "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')"});
  }

  [[nodiscard]] std::string append_only_ddl(const std::string& table) const override {
    return fmt::format(
        "CREATE TRIGGER {0}_no_update BEFORE UPDATE ON {0} BEGIN SELECT RAISE(ABORT, '{0} is append-only'); END;"
        "CREATE TRIGGER {0}_no_delete BEFORE DELETE ON {0} BEGIN SELECT RAISE(ABORT, '{0} is append-only'); END;",
        table);
  }

  [[nodiscard]] std::string drop_append_only_ddl(const std::string& table) const override {
    return fmt::format("DROP TRIGGER IF EXISTS {0}_no_update; DROP TRIGGER IF EXISTS {0}_no_delete;", table);
  }

  [[nodiscard]] bool is_unique_violation(const StoreError& e) const override {
    const auto* s = dynamic_cast<const SqliteError*>(&e);
    return s != nullptr && (s->code() == SQLITE_CONSTRAINT_UNIQUE || s->code() == SQLITE_CONSTRAINT_PRIMARYKEY);
  }

  [[nodiscard]] bool is_transient(const StoreError& e) const override {
    const auto* s = dynamic_cast<const SqliteError*>(&e);
    return s != nullptr && ((s->code() & 0xff) == SQLITE_BUSY || (s->code() & 0xff) == SQLITE_LOCKED);
  }

  // The moved documents left free pages behind; VACUUM gives them back (it waits for the busy
  // timeout like a writer, and a store that stays busy keeps its pages for later imports).
  void reclaim_space() override { sqlite3_exec(db_, "VACUUM", nullptr, nullptr, nullptr); }

 private:
  std::string journal_mode() {
    const auto rows = query("PRAGMA journal_mode", {});
    return rows.empty() ? std::string() : std::get<std::string>(rows[0][0]);
  }

  // Read-only, before anything could write to a damaged file.
  void check_integrity() {
    const auto rows = query("PRAGMA quick_check", {});
    if (rows.empty() || std::get<std::string>(rows[0][0]) != "ok") {
      throw StoreError(fmt::format("calibration store {}: the database is corrupt: {}", path_,
                                   rows.empty() ? std::string("no answer") : std::get<std::string>(rows[0][0])));
    }
    unchecked_ = false;
  }

  void check(int rc) const {
    if (rc != SQLITE_OK && rc != SQLITE_ROW && rc != SQLITE_DONE) {
      fail(sqlite3_errmsg(db_), sqlite3_extended_errcode(db_));
    }
  }

  [[noreturn]] void fail(const std::string& text, int code) const {
    if ((code & 0xff) == SQLITE_NOTADB || (code & 0xff) == SQLITE_CORRUPT) {
      throw SqliteError(
          fmt::format("calibration store {}: the database is corrupt or not a timerig store ({})", path_, text), code);
    }
    throw SqliteError(fmt::format("calibration store {}: {}", path_, text), code);
  }

  std::string path_;
  sqlite3* db_ = nullptr;
  bool unchecked_ = false;  ///< an existing file this connection has not yet checked
};

}  // namespace

std::unique_ptr<Store> make_sqlite_store(const std::string& path) { return std::make_unique<SqliteStore>(path); }

}  // namespace timerig::calibration
