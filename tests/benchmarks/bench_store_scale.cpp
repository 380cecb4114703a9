// A store that scales with the lab, on SQLite and (with TIMERIG_BENCH_PG_URL) PostgreSQL:
//  1. bytes per commissioning record in the store (a real one: `timerig commission` on the mock
//     bench, imported many times under fresh ids), against the same record's JSON text in a bare
//     table; the goal is <= 60 KB;
//  2. `db units`, `db history`, `db drift` at 10,000 records against 120 records in the same run,
//     in the store (open + query) and through the CLI (whose start-up, timed on an empty store, is
//     the floor); the goal is < 0.2 s at 10,000. PostgreSQL is timed as a lab's server settles
//     after a burst of imports: once autovacuum has analyzed the new rows (run here as VACUUM
//     ANALYZE; the planner without statistics doubles `db units`).
//   bench_store_scale TIMERIG SOURCE_DIR

#include <libpq-fe.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include <fmt/format.h>

#include "calibration/store.hpp"
#include "tests/benchmarks/postgres_bench_database.hpp"
#include "tests/calibration/concurrent_writers.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr int kSizeRecords = 40;
constexpr double kGoalBytes = 60e3;
constexpr double kGoalSeconds = 0.2;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

template <class F>
double median_seconds(F&& f, int runs = 5) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto start = Clock::now();
    f();
    t.push_back(since(start));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

std::string fresh_uuid(std::mt19937_64& rng) {
  std::uniform_int_distribution<unsigned> byte(0, 255);
  unsigned b[16];
  for (auto& v : b) {
    v = byte(rng);
  }
  b[6] = (b[6] & 0x0fU) | 0x40U;
  b[8] = (b[8] & 0x3fU) | 0x80U;
  return fmt::format(
      "{:02x}{:02x}{:02x}{:02x}-{:02x}{:02x}-{:02x}{:02x}-{:02x}{:02x}-{:02x}{:02x}{:02x}{:02x}{:02x}{:02x}", b[0],
      b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14], b[15]);
}

double pg_database_bytes(const std::string& url) {
  PGconn* conn = PQconnectdb(url.c_str());
  PQclear(PQexec(conn, "CHECKPOINT"));
  PGresult* r = PQexec(conn, "SELECT pg_database_size(current_database())");
  const double bytes = PQresultStatus(r) == PGRES_TUPLES_OK ? std::atof(PQgetvalue(r, 0, 0)) : 0.0;
  PQclear(r);
  PQfinish(conn);
  return bytes;
}

/// What autovacuum does to a table a burst of imports grew, a minute later: statistics for the
/// planner and the visibility map for index-only scans.
void pg_settle(const std::string& url) {
  PGconn* conn = PQconnectdb(url.c_str());
  PGresult* r = PQexec(conn, "VACUUM ANALYZE");
  const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK;
  PQclear(r);
  PQfinish(conn);
  if (!ok) {
    throw std::runtime_error("VACUUM ANALYZE failed on " + url);
  }
}

/// One real commissioning record of the mock quad, made by the CLI.
nlohmann::json commissioning_record(const std::string& timerig, const std::string& src, const fs::path& dir) {
  const std::string cmd = fmt::format(
      "{} --quiet commission --bench {}/fixtures/benches/mock.yaml --airframe {}/fixtures/airframes/quad-mock.yaml "
      "--yes --out {} >/dev/null 2>&1",
      timerig, src, src, dir.string());
  if (std::system(cmd.c_str()) != 0) {
    throw std::runtime_error("timerig commission failed: " + cmd);
  }
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".json") {
      std::ifstream in(e.path());
      return nlohmann::json::parse(in);
    }
  }
  throw std::runtime_error("timerig commission wrote no record");
}

/// The bytes one more copy of `record` adds to a store, over `kSizeRecords` copies imported after
/// a first one: the schema, and the first pages every table and index takes (PostgreSQL gives each
/// relation its own files), are there before the count starts.
double store_bytes_per_record(const std::string& url, const std::function<double()>& size,
                              const nlohmann::json& record) {
  std::mt19937_64 rng(7);
  const auto import = [&](timerig::calibration::Store& store, int i) {
    auto copy = record;
    copy["record_id"] = fresh_uuid(rng);
    copy["started_utc"] = fmt::format("2026-03-{:02}T10:00:00.000Z", 1 + i % 28);
    store.import_record(copy);
  };
  {
    auto store = timerig::calibration::open_store(url);
    import(*store, 0);
  }
  const double before = size();
  {
    auto store = timerig::calibration::open_store(url);
    for (int i = 1; i <= kSizeRecords; ++i) {
      import(*store, i);
    }
  }
  return (size() - before) / kSizeRecords;
}

/// `records` commissionings of quad airframes: 250 airframes x 40 commissionings at 10,000, each
/// record four units with their tau_up/tau_down.
std::vector<std::vector<nlohmann::json>> fleet(int records, int writers) {
  std::vector<std::vector<nlohmann::json>> out(static_cast<std::size_t>(writers));
  const int airframes = std::max(1, records / 40);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.6);
  for (int i = 0; i < records; ++i) {
    const int a = i % airframes;
    const int c = i / airframes;
    std::vector<timerig::test::MotorTruth> motors;
    const char* positions[] = {"front_right", "rear_left", "front_left", "rear_right"};
    for (int k = 0; k < 4; ++k) {
      motors.push_back(
          {fmt::format("MOT-F{:04}-{}", a, k), positions[k], 11 + k, 32.0 + k + noise(rng), 55.0 + k + noise(rng)});
    }
    out[static_cast<std::size_t>(i % writers)].push_back(
        timerig::test::motor_record(fmt::format("20{:02}-{:02}-{:02}T{:02}:{:02}:00.000Z", 26 + c / 12, 1 + c % 12,
                                                1 + a % 28, a / 28 % 24, a % 60),
                                    motors, fmt::format("quad-{:04}", a)));
  }
  return out;
}

double cli_seconds(const std::string& timerig, const std::string& url, const std::string& args) {
  const std::string cmd = fmt::format("{} db --db {} {} >/dev/null 2>&1", timerig, url, args);
  return median_seconds([&] {
    const int status = std::system(cmd.c_str());
    if (!WIFEXITED(status) || (WEXITSTATUS(status) != 0 && WEXITSTATUS(status) != 1)) {
      throw std::runtime_error("failed: " + cmd);
    }
  });
}

struct QueryTimes {
  double units = 0, history = 0, drift = 0;              // in the store: open + query
  double cli_units = 0, cli_history = 0, cli_drift = 0;  // the CLI, process start included
};

QueryTimes query_times(const std::string& timerig, const std::string& url) {
  QueryTimes q;
  const std::string unit = "MOT-F0001-2";  // 40 commissionings in either fleet
  q.units = median_seconds([&] { (void)timerig::calibration::open_store(url)->units(); });
  q.history = median_seconds([&] { (void)timerig::calibration::open_store(url)->history(unit); });
  q.drift = median_seconds([&] { (void)timerig::calibration::open_store(url)->drift({}); });
  q.cli_units = cli_seconds(timerig, url, "units");
  q.cli_history = cli_seconds(timerig, url, "history " + unit);
  q.cli_drift = cli_seconds(timerig, url, "drift");
  return q;
}

void print_queries(const std::string& backend, int records, const QueryTimes& q, const QueryTimes& small,
                   double cli_floor) {
  auto line = [&](const char* name, double t, double t_small, double cli, double cli_small) {
    fmt::print(
        "{} {:>5} records: db {:<7} store {:6.1f} ms ({:5.1f}x of 120 records)  cli {:6.1f} ms (start-up {:5.1f} ms, "
        "{:5.1f}x of 120 records)  {}\n",
        backend, records, name, 1e3 * t, t / t_small, 1e3 * cli, 1e3 * cli_floor, cli / cli_small,
        cli < kGoalSeconds ? "goal < 0.2 s met" : "goal < 0.2 s NOT met");
  };
  line("units", q.units, small.units, q.cli_units, small.cli_units);
  line("history", q.history, small.history, q.cli_history, small.cli_history);
  line("drift", q.drift, small.drift, q.cli_drift, small.cli_drift);
}

void scale(const std::string& backend, const std::string& timerig, const std::function<std::string(int)>& fresh) {
  constexpr int kLarge = 10000;
  constexpr int kSmall = 120;
  const std::string empty = fresh(0);
  timerig::calibration::open_store(empty);
  const double floor = cli_seconds(timerig, empty, "units");
  const std::string small_url = fresh(kSmall);
  const std::string large_url = fresh(kLarge);
  for (const auto& [url, n] : {std::pair{small_url, kSmall}, std::pair{large_url, kLarge}}) {
    timerig::calibration::open_store(url);
    const auto start = Clock::now();
    const auto run = timerig::test::run_writers(url, fleet(n, backend == "sqlite" ? 1 : 4), false);
    if (std::any_of(run.writer_codes.begin(), run.writer_codes.end(), [](int c) { return c != 0; })) {
      throw std::runtime_error(backend + ": an import failed");
    }
    fmt::print("{} {:>5} records imported in {:.1f} s\n", backend, n, since(start));
    if (backend == "postgresql") {
      pg_settle(url);
    }
  }
  const auto small = query_times(timerig, small_url);
  const auto large = query_times(timerig, large_url);
  print_queries(backend, kLarge, large, small, floor);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    fmt::print(stderr, "usage: bench_store_scale TIMERIG SOURCE_DIR\n");
    return 2;
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each line as it is measured, also when the run is cut short
  const std::string timerig = argv[1];
  const std::string src = argv[2];
  const fs::path dir = fs::temp_directory_path() / fmt::format("timerig-bench-scale-{}", ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const char* pg = std::getenv("TIMERIG_BENCH_PG_URL");
  try {
    const auto record = commissioning_record(timerig, src, dir / "commission");
    const double text = static_cast<double>(record.dump().size());

    // Baseline: the record's JSON text in a bare SQLite table, as the store kept it before.
    const fs::path bare = dir / "bare.sqlite";
    {
      sqlite3* db = nullptr;
      sqlite3_open(bare.c_str(), &db);
      sqlite3_exec(db, "CREATE TABLE r (id INTEGER PRIMARY KEY, j TEXT)", nullptr, nullptr, nullptr);
      sqlite3_close(db);
    }
    const double bare_before = static_cast<double>(fs::file_size(bare));
    {
      sqlite3* db = nullptr;
      sqlite3_open(bare.c_str(), &db);
      const std::string body = record.dump();
      for (int i = 0; i < kSizeRecords; ++i) {
        sqlite3_stmt* st = nullptr;
        sqlite3_prepare_v2(db, "INSERT INTO r (j) VALUES (?)", -1, &st, nullptr);
        sqlite3_bind_text(st, 1, body.data(), static_cast<int>(body.size()), SQLITE_STATIC);
        sqlite3_step(st);
        sqlite3_finalize(st);
      }
      sqlite3_close(db);
    }
    const double bare_per = (static_cast<double>(fs::file_size(bare)) - bare_before) / kSizeRecords;

    const fs::path sqlite_file = dir / "size.sqlite";
    const double sqlite_per = store_bytes_per_record(
        "sqlite://" + sqlite_file.string(),
        [&] { return fs::exists(sqlite_file) ? static_cast<double>(fs::file_size(sqlite_file)) : 0.0; }, record);
    fmt::print("commissioning record: JSON text {:.1f} KB, bare table {:.1f} KB/record\n", text / 1e3, bare_per / 1e3);
    fmt::print("sqlite     store: {:.1f} KB/record, {:.3f}x the bare table; goal <= 60 KB {}\n", sqlite_per / 1e3,
               sqlite_per / bare_per, sqlite_per <= kGoalBytes ? "met" : "NOT met");
    if (pg != nullptr) {
      const std::string url = timerig::test::fresh_database(pg, "timerig_bench_size");
      timerig::calibration::open_store(url);
      const double pg_per = store_bytes_per_record(
          url, [&] { return pg_database_bytes(url); }, record);
      fmt::print("postgresql store: {:.1f} KB/record, {:.3f}x the bare table; goal <= 60 KB {}\n", pg_per / 1e3,
                 pg_per / bare_per, pg_per <= kGoalBytes ? "met" : "NOT met");
    }

    scale("sqlite", timerig, [&](int n) { return "sqlite://" + (dir / fmt::format("scale-{}.sqlite", n)).string(); });
    if (pg != nullptr) {
      scale("postgresql", timerig,
            [&](int n) { return timerig::test::fresh_database(pg, fmt::format("timerig_bench_scale_{}", n)); });
    } else {
      fmt::print("postgresql: skipped, no server (TIMERIG_BENCH_PG_URL unset)\n");
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_store_scale: {}\n", e.what());
    fs::remove_all(dir);
    return 1;
  }
  fs::remove_all(dir);
  return 0;
}
