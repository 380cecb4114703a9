#pragma once
// `--conditions endurance`: a long run split into fixed windows. Each window keeps a streaming
// histogram (bounded memory), closes with its p50/p99 and the memory it held; at the end the
// windowed p99 is tested for a monotonic trend (Mann-Kendall) and the run fails on creep: a
// significant upward trend whose size over the run exceeds a tolerance. Memory per window is
// reported and must stay flat.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/config/config_node.hpp"
#include "core/record/record.hpp"
#include "core/stats/latency_histogram.hpp"
#include "core/time/timestamp.hpp"
#include "procedures/conditions/mann_kendall.hpp"

namespace timerig::procedures::conditions {

struct EnduranceConfig {
  Duration window = seconds(60);
  double alpha = 0.01;             ///< significance of the trend test
  double max_creep_pct = 5.0;      ///< allowed p99 growth over the run, percent of the first windows' p99
  double max_memory_growth = 2.0;  ///< last window's memory / first window's, at most

  /// From a `endurance:` map {window_s, alpha, max_creep_pct, max_memory_growth}; absent keys keep defaults.
  static EnduranceConfig parse(const std::optional<config::ConfigNode>& node);
};

struct WindowSummary {
  std::size_t index = 0;
  double start_s = 0;
  double end_s = 0;
  std::uint64_t n = 0;
  double p50_us = 0;
  double p99_us = 0;
  double max_us = 0;
  std::size_t histogram_bytes = 0;    ///< the window's streaming histogram
  std::optional<std::size_t> rss_kb;  ///< process resident memory at window close (real runs)
};

struct EnduranceVerdict {
  TrendTest trend;
  double creep_us = 0;       ///< Sen's slope × (windows - 1): the p99 growth over the run
  double creep_pct = 0;      ///< relative to the median p99 of the first three windows
  bool creeping = false;     ///< significant upward trend beyond max_creep_pct
  double memory_growth = 1;  ///< last window's memory / first window's
  bool memory_flat = true;
};

/// Reads the process's resident set size (/proc/self/statm), for real benches.
std::optional<std::size_t> process_rss_kb();

class EnduranceWindows {
 public:
  /// `memory_probe` is asked at each window close (nullptr on simulated runs: keeps records
  /// reproducible under a seed).
  EnduranceWindows(EnduranceConfig config, HostTime start,
                   std::function<std::optional<std::size_t>()> memory_probe = nullptr);

  /// A latency observed at host time `at` (windows close as time passes them).
  void add(HostTime at, Duration latency);
  /// Closes the current window at `end` (if it holds samples) and judges the run.
  EnduranceVerdict finish(HostTime end);

  [[nodiscard]] const std::vector<WindowSummary>& windows() const { return windows_; }
  [[nodiscard]] const EnduranceConfig& config() const { return config_; }

  /// Adds the verdict to a record: measurements with limits, results.endurance, and plots of the
  /// windowed p50/p99 and of memory per window.
  void apply_to(record::Record& rec, const EnduranceVerdict& verdict) const;

 private:
  void close_window(HostTime end);

  EnduranceConfig config_;
  HostTime start_;
  HostTime window_start_;
  std::function<std::optional<std::size_t>()> memory_probe_;
  stats::LatencyHistogram current_;
  std::vector<WindowSummary> windows_;
};

}  // namespace timerig::procedures::conditions
