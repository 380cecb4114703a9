// Many benches, one store: writer processes importing at once with a drift query beside them, run
// against a real PostgreSQL server (eight writers) and against SQLite (two). Every record must be
// stored exactly once, no writer may see an error, and the append-only history must stay whole.
// Plus the retry itself, made to happen on purpose: a lock held past SQLite's busy timeout, and a
// deadlock on PostgreSQL.

#include <libpq-fe.h>
#include <sqlite3.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <future>
#include <map>
#include <set>
#include <thread>

#include "calibration/store.hpp"
#include "core/errors.hpp"
#include "tests/calibration/concurrent_writers.hpp"
#include "tests/calibration/store_fixture.hpp"

using namespace timerig;
using namespace timerig::calibration;
using timerig::test::TestStore;

namespace {

constexpr int kRecordsPerWriter = 50;

/// Every record exactly once with all its values, each unit's history whole and chained, and the
/// rows still append-only.
void check_store(const TestStore& t, const std::vector<std::vector<nlohmann::json>>& records) {
  auto store = open_store(t.url());
  std::size_t total = 0;
  // unit -> (start, tau_up) of every record that carried it: the history it must have, in order.
  std::map<std::string, std::vector<std::pair<std::string, double>>> expected;
  for (const auto& bench : records) {
    for (const auto& r : bench) {
      ++total;
      CHECK(store->contains_record(r["record_id"].get<std::string>()));
      for (const auto& v : r["results"]["calibration"]) {
        if (v["quantity"] == "tau_up_ms") {
          expected[v["key"].get<std::string>()].emplace_back(r["started_utc"], v["value"]);
        }
      }
    }
  }
  CHECK(store->record_count() == total);
  CHECK(store->value_count() == total * 8);
  std::string duplicates;
  REQUIRE(t.raw("SELECT COUNT(*) FROM (SELECT record_id FROM records GROUP BY record_id HAVING COUNT(*) > 1) d",
                &duplicates)
              .empty());
  CHECK(duplicates == "0");
  for (auto& [unit, commissionings] : expected) {
    std::sort(commissionings.begin(), commissionings.end());
    std::vector<std::pair<std::string, double>> stored;
    for (const auto& c : store->history(unit)) {
      for (const auto& ch : c.values) {
        if (ch.value.quantity == "tau_up_ms") {
          stored.emplace_back(c.provenance.started_utc, ch.value.value);
        }
      }
    }
    INFO(unit);
    CHECK(stored == commissionings);
  }
  CHECK_THAT(t.raw("UPDATE calibration_values SET value = 1"), Catch::Contains("append-only"));
  CHECK_THAT(t.raw("DELETE FROM records"), Catch::Contains("append-only"));
  // A sample of documents reads back exactly as imported.
  for (const auto& bench : records) {
    CHECK(store->record_text(bench.back()["record_id"].get<std::string>()) == bench.back().dump());
  }
}

}  // namespace

#ifdef TIMERIG_TEST_POSTGRES

TEST_CASE("eight benches import 50 records each into one PostgreSQL at once, a drift query beside them") {
  TestStore t;
  open_store(t.url());  // created once: the writers race on data, the migration has its own test
  std::vector<std::vector<nlohmann::json>> records;
  for (int w = 0; w < 8; ++w) {
    records.push_back(test::bench_records(w, kRecordsPerWriter));
  }
  const auto run = test::run_writers(t.url(), records, true);
  CHECK(run.writer_codes == std::vector<int>(8, 0));
  CHECK(run.reader_code == 0);
  check_store(t, records);
}

namespace {
/// A second session on the store's database, outside the store.
class Session {
 public:
  explicit Session(const std::string& url) : conn_(PQconnectdb(url.c_str())) {
    REQUIRE(PQstatus(conn_) == CONNECTION_OK);
  }
  ~Session() { PQfinish(conn_); }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  std::string run(const std::string& sql) {
    PGresult* res = PQexec(conn_, sql.c_str());
    const auto status = PQresultStatus(res);
    std::string out = status == PGRES_TUPLES_OK && PQntuples(res) > 0 ? PQgetvalue(res, 0, 0) : "";
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
      out = std::string("error: ") + PQresultErrorMessage(res);
    }
    PQclear(res);
    return out;
  }

 private:
  PGconn* conn_;
};
}  // namespace

TEST_CASE("a deadlock with another session is retried inside the store and never reaches the caller") {
  TestStore t;
  open_store(t.url());
  const auto record = test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors());
  auto store = open_store(t.url());
  Session other(t.url());
  // The other session holds the record's rig and, below, wants its bench: the store's import takes
  // the bench first and then waits for the rig. The other session checks for deadlocks late, so the
  // store's session is the one PostgreSQL aborts.
  REQUIRE(other.run("BEGIN").empty());
  REQUIRE(other.run("SET LOCAL deadlock_timeout = '30s'").empty());
  REQUIRE(other.run("INSERT INTO rigs (serial) VALUES ('SIM-RIG-0001')").empty());
  auto import = std::async(std::launch::async, [&] { return store->import_record(record); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (other.run("SELECT COUNT(*) FROM pg_locks l JOIN pg_stat_activity a ON a.pid = l.pid WHERE NOT l.granted "
                   "AND a.datname = current_database()") == "0") {
    REQUIRE(std::chrono::steady_clock::now() < deadline);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  CHECK(other.run("INSERT INTO benches (name) VALUES ('mock-bench')").empty());  // waits until the store gave up
  CHECK(other.run("COMMIT").empty());
  const ImportResult result = import.get();
  // At least the one retry; on a loaded host the retry can beat the other session to the bench row
  // and deadlock once more before it goes through.
  CHECK(result.attempts >= 2);
  CHECK(store->record_count() == 1);
  CHECK(store->value_count() == 8);
}

#else

TEST_CASE("two benches import 50 records each into one SQLite file at once, a drift query beside them") {
  TestStore t;
  open_store(t.url());
  const std::vector<std::vector<nlohmann::json>> records = {test::bench_records(0, kRecordsPerWriter),
                                                            test::bench_records(1, kRecordsPerWriter)};
  const auto run = test::run_writers(t.url(), records, true);
  CHECK(run.writer_codes == std::vector<int>{0, 0});
  CHECK(run.reader_code == 0);
  check_store(t, records);
}

TEST_CASE("a write lock held past SQLite's busy timeout makes the import wait and retry, not fail") {
  TestStore t;
  auto store = open_store(t.url());
  sqlite3* other = nullptr;
  REQUIRE(sqlite3_open(t.sqlite_path().c_str(), &other) == SQLITE_OK);
  REQUIRE(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) == SQLITE_OK);
  const auto record = test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors());
  auto import = std::async(std::launch::async, [&] { return store->import_record(record); });
  // Longer than one busy timeout (2 s), far shorter than the retries' bound.
  CHECK(import.wait_for(std::chrono::milliseconds(3000)) == std::future_status::timeout);
  REQUIRE(sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr) == SQLITE_OK);
  sqlite3_close(other);
  const ImportResult result = import.get();
  CHECK(result.attempts >= 2);
  CHECK(store->record_count() == 1);
}

#endif
