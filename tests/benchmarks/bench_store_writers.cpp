// Many benches, one PostgreSQL: records per second stored by 1, 2, 4 and 8 writer processes at
// once, each importing commissioning-sized records (raw samples included), against the single
// writer's rate measured in the same run. Needs TIMERIG_BENCH_PG_URL (with_postgres.sh sets it).

#include <libpq-fe.h>

#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "calibration/store.hpp"
#include "tests/benchmarks/postgres_bench_database.hpp"
#include "tests/calibration/concurrent_writers.hpp"

namespace {

constexpr int kPerWriter = 50;
// A commissioning of the mock quad carries ~11,000 (x, y) samples of its step responses.
constexpr std::size_t kRawSamples = 11000;

}  // namespace

int main() {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each line as it is measured
  const char* admin = std::getenv("TIMERIG_BENCH_PG_URL");
  if (admin == nullptr) {
    fmt::print("bench_store_writers: skipped, no PostgreSQL server (TIMERIG_BENCH_PG_URL unset)\n");
    return 0;
  }
  double single = 0;
  for (const int writers : {1, 2, 4, 8}) {
    const std::string url = timerig::test::fresh_database(admin, fmt::format("timerig_bench_writers_{}", writers));
    timerig::calibration::open_store(url);  // migrated once, before the clock starts
    std::vector<std::vector<nlohmann::json>> records;
    for (int w = 0; w < writers; ++w) {
      records.push_back(timerig::test::bench_records(w, kPerWriter, kRawSamples));
    }
    const auto run = timerig::test::run_writers(url, records, false);
    for (const int code : run.writer_codes) {
      if (code != 0) {
        fmt::print("bench_store_writers: a writer failed (exit {})\n", code);
        return 1;
      }
    }
    const auto stored = timerig::calibration::open_store(url)->record_count();
    if (stored != static_cast<std::size_t>(writers * kPerWriter)) {
      fmt::print("bench_store_writers: {} records stored of {}\n", stored, writers * kPerWriter);
      return 1;
    }
    const double rate = static_cast<double>(writers * kPerWriter) / run.seconds;
    if (writers == 1) {
      single = rate;
    }
    fmt::print("{} writer(s): {} records in {:.2f} s, {:.1f} records/s, {:.2f}x the single writer ({} stored)\n",
               writers, writers * kPerWriter, run.seconds, rate, rate / single, stored);
  }
  return 0;
}
