#pragma once
// A fresh, empty store for one test case on the backend this suite was built for: an SQLite file in
// a temporary folder, or a new database on the throw-away PostgreSQL server that the ctest fixture
// (postgres_fixture.sh) started. Without that server's binaries the case exits 77 (skipped) and says why.
// Also raw access to the same database, for what the store itself refuses to do (updates, deletes,
// integrity checks, planting a newer schema).

#include <libpq-fe.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "tests/support/scratch_dir.hpp"

namespace timerig::test {

class TestStore {
 public:
  TestStore() {
    static std::atomic<int> counter{0};
    const int n = counter++;
#ifdef TIMERIG_TEST_POSTGRES
    const std::filesystem::path state(TIMERIG_PG_STATE_DIR);
    if (std::filesystem::exists(state / "skip")) {
      std::ifstream in(state / "skip");
      std::string reason;
      std::getline(in, reason);
      std::fprintf(stdout, "skipped: %s\n", reason.c_str());
      std::fflush(stdout);
      std::_Exit(77);
    }
    std::ifstream in(state / "url");
    if (!(in >> admin_url_)) {
      std::fprintf(stdout, "no PostgreSQL server: %s/url is missing (run through ctest, which starts it)\n",
                   state.c_str());
      std::fflush(stdout);
      std::_Exit(1);
    }
    name_ = fmt::format("timerig_test_{}_{}", ::getpid(), n);
    admin(fmt::format("DROP DATABASE IF EXISTS {}", name_));
    admin(fmt::format("CREATE DATABASE {}", name_));
    const auto slash = admin_url_.rfind('/');
    url_ = admin_url_.substr(0, slash + 1) + name_;
#else
    (void)n;
    dir_ = scratch_dir("store");
    path_ = (dir_ / "calibration.sqlite").string();
    url_ = "sqlite://" + path_;
#endif
  }

  ~TestStore() {
#ifdef TIMERIG_TEST_POSTGRES
    if (!name_.empty()) {
      admin(fmt::format("DROP DATABASE IF EXISTS {} WITH (FORCE)", name_));
    }
#else
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
#endif
  }
  TestStore(const TestStore&) = delete;
  TestStore& operator=(const TestStore&) = delete;

  [[nodiscard]] const std::string& url() const { return url_; }
  [[nodiscard]] static bool postgres() {
#ifdef TIMERIG_TEST_POSTGRES
    return true;
#else
    return false;
#endif
  }
  [[nodiscard]] const std::string& sqlite_path() const { return path_; }

  /// Runs one statement on the store's database outside the store; returns the error ("" if none)
  /// and puts the first column of the first row in `*first` when given.
  std::string raw(const std::string& sql, std::string* first = nullptr) const {
#ifdef TIMERIG_TEST_POSTGRES
    return pg(url_, sql, first);
#else
    sqlite3* db = nullptr;
    sqlite3_open(path_.c_str(), &db);
    sqlite3_busy_timeout(db, 10000);
    sqlite3_stmt* stmt = nullptr;
    std::string error;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
      error = sqlite3_errmsg(db);
    } else {
      const int rc = sqlite3_step(stmt);
      if (rc == SQLITE_ROW && first != nullptr) {
        const auto* text = sqlite3_column_text(stmt, 0);
        *first = text != nullptr ? reinterpret_cast<const char*>(text) : "";
      } else if (rc != SQLITE_ROW && rc != SQLITE_DONE) {
        error = sqlite3_errmsg(db);
      }
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return error;
#endif
  }

 private:
  static std::string pg(const std::string& url, const std::string& sql, std::string* first) {
    PGconn* conn = PQconnectdb(url.c_str());
    PQsetNoticeProcessor(
        conn, [](void*, const char*) {}, nullptr);  // "does not exist, skipping" and such
    std::string error;
    if (PQstatus(conn) != CONNECTION_OK) {
      error = PQerrorMessage(conn);
    } else {
      PGresult* res = PQexec(conn, sql.c_str());
      const auto status = PQresultStatus(res);
      if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
        error = PQresultErrorMessage(res);
      } else if (first != nullptr && PQntuples(res) > 0) {
        *first = PQgetvalue(res, 0, 0);
      }
      PQclear(res);
    }
    PQfinish(conn);
    return error;
  }

  void admin(const std::string& sql) const {
    const std::string error = pg(admin_url_, sql, nullptr);
    if (!error.empty()) {
      std::fprintf(stderr, "PostgreSQL test server: %s: %s\n", sql.c_str(), error.c_str());
      std::_Exit(1);
    }
  }

  std::string url_;
  std::string admin_url_;
  std::string name_;
  std::filesystem::path dir_;
  std::string path_;
};

}  // namespace timerig::test
