#pragma once
// `--conditions endurance`: a long run split into fixed windows. Each window keeps a streaming
// histogram (bounded memory), closes with its p50/p99, the process's resident memory and the count
// of the run's live work objects (on a simulated bench, the world's pending events); at the end
// the windowed p99 is tested for a monotonic trend (Mann-Kendall) and the run fails on creep: a
// significant upward trend whose size over the run exceeds a tolerance. Memory fails the same way:
// resident memory or live objects that grow significantly from window to window (a leak), or a
// last window holding more than max_memory_growth times the first.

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
  /// Resident memory may grow this much over the run (Sen's slope x windows) before a significant
  /// upward trend counts as a leak: allocators settle in steps.
  double max_memory_creep_kb = 2048.0;

  /// From a `endurance:` map {window_s, alpha, max_creep_pct, max_memory_growth,
  /// max_memory_creep_kb}; absent keys keep defaults.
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
  std::size_t histogram_bytes = 0;          ///< the window's streaming histogram
  std::optional<std::size_t> rss_kb;        ///< process resident memory at window close
  std::optional<std::size_t> live_objects;  ///< the run's live work objects at window close
};

struct EnduranceVerdict {
  TrendTest trend;
  double creep_us = 0;       ///< Sen's slope × (windows - 1): the p99 growth over the run
  double creep_pct = 0;      ///< relative to the median p99 of the first three windows
  bool creeping = false;     ///< significant upward trend beyond max_creep_pct
  double memory_growth = 1;  ///< last window's memory / first window's
  TrendTest memory_trend;    ///< of the resident memory per window (after the first)
  double memory_creep_kb = 0;
  bool memory_creeping = false;  ///< a significant upward trend beyond max_memory_creep_kb
  TrendTest objects_trend;
  bool objects_creeping = false;  ///< live objects growing significantly, by more than a tenth
  bool memory_flat = true;
};

/// Reads the process's resident set size (/proc/self/statm).
std::optional<std::size_t> process_rss_kb();

class EnduranceWindows {
 public:
  using Probe = std::function<std::optional<std::size_t>()>;
  /// `memory_probe` (resident memory, kB) and `objects_probe` (live work objects) are asked at each
  /// window close; either may be null.
  EnduranceWindows(EnduranceConfig config, HostTime start, Probe memory_probe = nullptr, Probe objects_probe = nullptr);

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
  void judge_memory_trend(EnduranceVerdict& v) const;

  EnduranceConfig config_;
  HostTime start_;
  HostTime window_start_;
  Probe memory_probe_;
  Probe objects_probe_;
  stats::LatencyHistogram current_;
  std::vector<WindowSummary> windows_;
};

}  // namespace timerig::procedures::conditions
