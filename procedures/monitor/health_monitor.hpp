#pragma once
// Live health (`timerig monitor`): each adapter reports what it published and how late; once per
// second the monitor summarizes, per adapter, the latency p50/p99 over a sliding window (a ring of
// one-second streaming histograms, so memory is bounded), the publisher's staleness, and — where a
// clock-sync estimator runs — its residual and uncertainty. A watchdog raises alarms when the
// running p99 approaches the budget, a publisher goes stale, or sync residuals grow.
//
// Bench settings (all optional):
//   procedures:
//     monitor: {window_s: 10, budget_p99_ms: 12, approach_fraction: 0.9, stale_after_ms: 500,
//               residual_sigmas: 3}

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config/config_node.hpp"
#include "core/stats/latency_histogram.hpp"
#include "core/time/timestamp.hpp"

namespace timerig::procedures::monitor {

struct MonitorConfig {
  Duration window = seconds(10);
  std::optional<double> budget_p99_ms;
  double approach_fraction = 0.9;  ///< alarm when the running p99 passes this fraction of the budget
  Duration stale_after = milliseconds(500);
  double residual_sigmas = 3.0;  ///< alarm when |residual| exceeds this many sigmas of uncertainty
  std::size_t residual_trend_points = 20;

  static MonitorConfig parse(const std::optional<config::ConfigNode>& node);
};

/// One reading of a clock-sync estimator: how far its prediction was from the latest exchange, and
/// the uncertainty it claims.
struct SyncReading {
  double residual_us = 0;
  double uncertainty_us = 0;
  bool converged = false;
  /// How far the exchange itself may put its offset sample off the truth (half its round trip in
  /// excess of the fastest one seen): path delays the estimate cannot be blamed for. The residual
  /// alarm allows this on top of residual_sigmas * uncertainty.
  std::optional<double> allowance_us;
};
using SyncProbe = std::function<std::optional<SyncReading>()>;

struct AdapterHealth {
  std::string adapter;
  double t_s = 0;
  std::uint64_t n = 0;  ///< messages in the window
  std::optional<double> p50_ms, p99_ms;
  std::optional<double> staleness_ms;  ///< since the last publish; none before the first
  std::optional<SyncReading> sync;
  std::vector<std::string> alarms;
  /// Beside each alarm, which watchdog raised it (one of HealthMonitor::watchdogs()).
  std::vector<std::string> alarm_kinds;
  std::uint64_t total_n = 0;   ///< messages since the start
  double total_latency_s = 0;  ///< their latencies summed

  [[nodiscard]] nlohmann::json to_json() const;
  [[nodiscard]] std::string to_line() const;
};

/// Per-adapter watchdog settings where an adapter differs from the bench-wide ones.
struct AdapterOptions {
  /// Compare this adapter's p99 against budget_p99_ms (a sync link's round trips are not the budget's latency).
  bool checks_budget = true;
  /// Staleness threshold of this adapter (a publisher slower than the default needs a longer one).
  std::optional<Duration> stale_after;
};

class HealthMonitor {
 public:
  HealthMonitor(MonitorConfig config, HostTime start);

  /// Registers an adapter (optionally with its sync estimator); returns its index.
  std::size_t add_adapter(std::string name, SyncProbe sync = nullptr, AdapterOptions options = {});
  /// Attaches a sync probe to an adapter added before (when the probe needs the adapter's index).
  void set_sync_probe(std::size_t adapter, SyncProbe sync) { adapters_.at(adapter).sync = std::move(sync); }
  void observe(std::size_t adapter, HostTime published, Duration latency);
  /// The health of every adapter at `now`; call once per second.
  std::vector<AdapterHealth> tick(HostTime now);

  /// The watchdogs that look at an adapter, by the names alarm_kinds uses: "p99_budget" (when a
  /// budget is set and the adapter checks it), "stale", and "sync_residual", "sync_trend" (with a
  /// sync probe).
  [[nodiscard]] std::vector<std::string> watchdogs(std::size_t adapter) const;
  [[nodiscard]] std::uint64_t alarms_raised() const { return alarms_raised_; }
  [[nodiscard]] const MonitorConfig& config() const { return config_; }

 private:
  struct Adapter {
    std::string name;
    SyncProbe sync;
    AdapterOptions options;
    std::deque<stats::LatencyHistogram> seconds;  ///< newest at the back
    std::optional<HostTime> last_publish;
    std::deque<double> residuals;
    std::uint64_t total_n = 0;
    long double total_latency_ns = 0;
  };
  void rotate(Adapter& a, HostTime now);

  MonitorConfig config_;
  HostTime start_;
  std::vector<Adapter> adapters_;
  std::uint64_t alarms_raised_ = 0;
};

}  // namespace timerig::procedures::monitor
