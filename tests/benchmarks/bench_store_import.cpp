// Import cost of the calibration store against the floor of one durable SQLite commit, measured in
// the same process on the same disk: a bare table, WAL, synchronous=FULL, one row per transaction.
// The ratio is what the checks, the dimension rows and the per-value inserts cost on top.

#include <sqlite3.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "calibration/store.hpp"
#include "tests/calibration/record_builder.hpp"
#include "tests/support/scratch_dir.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kRecords = 200;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

int main() {
  namespace fs = std::filesystem;
  const fs::path dir = timerig::test::scratch_dir("bench-store");

  std::vector<std::string> bodies;
  std::vector<nlohmann::json> records;
  for (int i = 0; i < kRecords; ++i) {
    records.push_back(timerig::test::motor_record(fmt::format("2026-01-01T00:{:02}:{:02}.000Z", i / 60, i % 60),
                                                  timerig::test::quad_mock_motors()));
    bodies.push_back(records.back().dump());
  }

  // Baseline: one insert of the record's JSON per durable transaction.
  sqlite3* db = nullptr;
  sqlite3_open((dir / "bare.sqlite").c_str(), &db);
  sqlite3_exec(db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL; CREATE TABLE r (id INTEGER PRIMARY KEY, j TEXT)",
               nullptr, nullptr, nullptr);
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO r (j) VALUES (?)", -1, &insert, nullptr);
  auto start = Clock::now();
  for (const auto& body : bodies) {
    sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    sqlite3_bind_text(insert, 1, body.data(), static_cast<int>(body.size()), SQLITE_STATIC);
    sqlite3_step(insert);
    sqlite3_reset(insert);
    sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
  }
  const double bare_s = seconds_since(start);
  sqlite3_finalize(insert);
  sqlite3_close(db);

  auto store = timerig::calibration::open_store("sqlite://" + (dir / "store.sqlite").string());
  start = Clock::now();
  for (const auto& r : records) {
    store->import_record(r);
  }
  const double store_s = seconds_since(start);

  fmt::print("store import: {:.3f} ms/record (8 values), bare durable insert: {:.3f} ms/record, ratio {:.2f}\n",
             1e3 * store_s / kRecords, 1e3 * bare_s / kRecords, store_s / bare_s);
  store.reset();
  fs::remove_all(dir);
  return 0;
}
