#pragma once
// Benches writing one store at once: writer processes, each importing its own records as fast as it
// can once all are started, and optionally a reader process running drift and units beside them
// until the last writer is done. Used by the concurrency tests and the writers benchmark.

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "calibration/store.hpp"
#include "tests/calibration/record_builder.hpp"

namespace timerig::test {

/// A pool of eight motor units that the benches share: bench w's record i commissions four of them,
/// starting at a different unit and in a different order each time, so that writers need the same
/// unit rows at the same moment in every order.
inline std::vector<MotorTruth> shared_pool_motors(int writer, int record) {
  static const char* kPositions[] = {"front_right", "rear_left", "front_left", "rear_right"};
  std::vector<MotorTruth> out;
  for (int k = 0; k < 4; ++k) {
    const int unit = (writer * 3 + record + ((writer + record) % 2 == 0 ? k : 3 - k)) % 8;
    out.push_back({fmt::format("MOT-P{:04}", unit), kPositions[k], 10 + k, 30.0 + unit + 0.01 * record,
                   55.0 + unit + 0.01 * writer});
  }
  return out;
}

/// Bench w's records (distinct start times across benches), built before any process forks: their
/// ids are what the checks count. `raw_samples` > 0 gives each the raw data of a commissioning.
inline std::vector<nlohmann::json> bench_records(int writer, int count, std::size_t raw_samples = 0) {
  std::vector<nlohmann::json> out;
  for (int i = 0; i < count; ++i) {
    auto r = motor_record(fmt::format("2026-{:02}-{:02}T{:02}:{:02}:{:02}.000Z", 1 + i / 1680 % 12, 1 + i / 60 % 28,
                                      writer, i % 60, i / 20160 % 60),
                          shared_pool_motors(writer, i), fmt::format("quad-{:02}", (writer + i) % 5));
    r["bench"]["name"] = fmt::format("bench-{}", writer);
    if (raw_samples > 0) {
      r = with_raw_samples(std::move(r), raw_samples, static_cast<unsigned>(writer * 100000 + i));
    }
    out.push_back(std::move(r));
  }
  return out;
}

struct WritersRun {
  std::vector<int> writer_codes;
  int reader_code = 0;  ///< 0 also when there was no reader
  double seconds = 0;   ///< from the start signal until the last writer exited
};

namespace detail {
inline int wait_child(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
}  // namespace detail

/// Forks one writer per entry of `records` (and the reader when `with_reader`), opens the store in
/// each, starts them all at once and waits for them. A writer or the reader exits 1 on any error
/// (printed).
inline WritersRun run_writers(const std::string& url, const std::vector<std::vector<nlohmann::json>>& records,
                              bool with_reader) {
  int go[2];
  int done[2];
  if (::pipe(go) != 0 || ::pipe(done) != 0) {
    throw std::runtime_error("pipe failed");
  }
  std::vector<pid_t> writers;
  for (std::size_t w = 0; w < records.size(); ++w) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(go[1]);
      int code = 0;
      try {
        auto store = calibration::open_store(url);
        char byte = 0;
        if (::read(go[0], &byte, 1) != 1) {
          std::_Exit(3);
        }
        for (const auto& r : records[w]) {
          store->import_record(r);
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "writer %zu: %s\n", w, e.what());
        code = 1;
      }
      std::_Exit(code);
    }
    writers.push_back(pid);
  }
  pid_t reader = -1;
  if (with_reader) {
    reader = ::fork();
    if (reader == 0) {
      ::close(done[1]);
      ::close(go[1]);
      int code = 0;
      try {
        auto store = calibration::open_store(url);
        ::fcntl(done[0], F_SETFL, O_NONBLOCK);
        char byte = 0;
        // Started with the writers, so that its first round already runs beside them; then until
        // every holder of the done pipe's write end is gone: all writers exited.
        if (::read(go[0], &byte, 1) != 1) {
          std::_Exit(3);
        }
        do {
          (void)store->drift({});
          (void)store->units();
        } while (::read(done[0], &byte, 1) != 0);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "reader: %s\n", e.what());
        code = 1;
      }
      std::_Exit(code);
    }
  }
  ::close(go[0]);
  ::close(done[0]);
  const auto start = std::chrono::steady_clock::now();
  const std::string signal(records.size() + (with_reader ? 1 : 0), 'g');
  if (::write(go[1], signal.data(), signal.size()) != static_cast<ssize_t>(signal.size())) {
    throw std::runtime_error("start signal failed");
  }
  ::close(go[1]);
  WritersRun run;
  for (const pid_t pid : writers) {
    run.writer_codes.push_back(detail::wait_child(pid));
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ::close(done[1]);
  if (reader > 0) {
    run.reader_code = detail::wait_child(reader);
  }
  return run;
}

}  // namespace timerig::test
