#pragma once
// `--conditions loaded`: the bench file's `load:` section starts load generators for the duration
// of a procedure.
//
//   load:
//     cpu_threads: 2          # busy threads (real benches)
//     memory_mb: 256          # a buffer kept hot by a thread that rewrites it (real benches)
//     io_mb_s: 20             # a writer thread with fsync, into io_dir (real benches)
//     io_dir: /tmp
//     mock:                   # simulated benches: competing traffic on the mock pipeline's shared link
//       traffic_hz: 400
//       service: {dist: uniform, min_us: 200, max_us: 900}
//
// Real benches run real stressors as threads; simulated ones get extra mock traffic, so a loaded
// mocked run shows the queueing a loaded host would.

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config/bench.hpp"
#include "core/stats/distribution.hpp"
#include "drivers/pipeline/message_pipeline.hpp"

namespace timerig::procedures::conditions {

/// `load.mock`: competing traffic on a simulated pipeline's shared link.
using MockTraffic = drivers::pipeline::LinkTraffic;

struct LoadSpec {
  int cpu_threads = 0;
  double memory_mb = 0;
  double io_mb_s = 0;
  std::string io_dir = "/tmp";
  std::optional<MockTraffic> mock;

  [[nodiscard]] bool empty() const { return cpu_threads == 0 && memory_mb == 0 && io_mb_s == 0 && !mock; }
  /// Stressors for a real host (mock traffic aside).
  [[nodiscard]] bool has_real_load() const { return cpu_threads > 0 || memory_mb > 0 || io_mb_s > 0; }
  /// The settings, for a record's `results.load.settings`.
  [[nodiscard]] nlohmann::json to_json() const;
  /// One line for records and logs: "2 cpu threads, 256 MB memory, 20 MB/s io".
  [[nodiscard]] std::string describe() const;
};

/// Reads the bench's `load:` section (empty spec when absent), with file:line:key errors.
LoadSpec parse_load(const config::Bench& bench);

/// Runs the real stressors of a spec until destroyed (threads joined, files removed).
class LoadGenerators {
 public:
  explicit LoadGenerators(const LoadSpec& spec);
  LoadGenerators(const LoadGenerators&) = delete;
  LoadGenerators& operator=(const LoadGenerators&) = delete;
  ~LoadGenerators();

  [[nodiscard]] std::size_t threads() const { return threads_.size(); }
  /// Work done so far (spins, bytes rewritten, bytes written), proof that the load really ran.
  [[nodiscard]] std::uint64_t cpu_iterations() const { return cpu_iterations_; }
  [[nodiscard]] std::uint64_t memory_bytes_touched() const { return memory_touched_; }
  [[nodiscard]] std::uint64_t io_bytes_written() const { return io_written_; }
  /// What the stressors achieved since they started, per second of host time: the evidence that
  /// the run was loaded (`results.load.achieved`).
  [[nodiscard]] nlohmann::json achieved_json() const;

 private:
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> cpu_iterations_{0};
  std::atomic<std::uint64_t> memory_touched_{0};
  std::atomic<std::uint64_t> io_written_{0};
  std::vector<std::thread> threads_;
  std::string io_file_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace timerig::procedures::conditions
