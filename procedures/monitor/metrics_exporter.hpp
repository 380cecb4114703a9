#pragma once
// The monitor's health in the Prometheus text exposition format (version 0.0.4), for a lab's
// Prometheus to scrape from `timerig monitor --metrics HOST:PORT`. Names follow Prometheus
// conventions: the timerig_ prefix, base units (seconds), _total for counters; every series carries
// the bench (and the rig serial where there is a rig), adapter series their adapter, camera series
// their camera model.
//
//   timerig_frame_age_seconds{quantile}       summary per camera: sliding-window p50/p99, _sum/_count since start
//   timerig_frames_dropped_total              counter per camera
//   timerig_adapter_staleness_seconds         gauge per adapter: since its last publish
//   timerig_adapter_messages_total            counter per adapter
//   timerig_watchdog_alarm{alarm}             gauge per adapter and watchdog: 1 while it alarms
//   timerig_watchdog_alarms_total{alarm}      counter: seconds in which it alarmed
//   timerig_clock_offset_seconds              gauge: rig clock - host clock, now
//   timerig_clock_offset_uncertainty_seconds  gauge: its one sigma
//   timerig_clock_offset_error_bound_seconds  gauge: a bound on the offset's error whatever the path asymmetry
//   timerig_clock_sync_converged              gauge 0/1
//   timerig_clock_sync_exchanges_total, timerig_clock_sync_rejected_exchanges_total, timerig_clock_sync_resets_total
//   timerig_clock_sync_residual_seconds       gauge: the last checked exchange minus the prediction
//   timerig_clock_sync_round_trip_seconds     summary of the exchanges' round trips

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "procedures/monitor/health_monitor.hpp"

namespace timerig::procedures::monitor {

/// A summary: quantiles over the monitor's sliding window, count and sum since the start.
struct SummaryMetric {
  std::vector<std::pair<double, double>> quantiles;  ///< (quantile, seconds)
  double sum_s = 0;
  std::uint64_t count = 0;
};

struct AdapterMetrics {
  std::string adapter;
  /// Set for adapters that carry camera frames (the bench camera, or the simulated bench's
  /// pipeline of its camera): their latencies are frame ages.
  std::optional<std::string> camera_model;
  SummaryMetric latency;  ///< frame ages of a camera, round trips of the rig-sync adapter
  std::optional<double> staleness_s;
  std::uint64_t messages_total = 0;
  std::optional<std::uint64_t> dropped_frames_total;
  std::map<std::string, bool> alarms;  ///< every watchdog of the adapter: is it alarming now
  std::map<std::string, std::uint64_t> alarms_total;
};

struct ClockSyncMetrics {
  double offset_s = 0;
  double uncertainty_s = 0;
  /// A bound on |offset error| that holds whatever the path asymmetry, where the sync publishes one.
  std::optional<double> error_bound_s;
  bool converged = false;
  std::uint64_t exchanges_total = 0;
  std::uint64_t rejected_total = 0;
  std::uint64_t resets_total = 0;
  std::optional<double> residual_s;
};

struct MonitorMetrics {
  std::string bench;
  std::string rig_serial;  ///< empty on a bench without a rig
  std::vector<AdapterMetrics> adapters;
  std::optional<ClockSyncMetrics> sync;
};

/// The exposition text: HELP and TYPE once per metric family, label values escaped.
std::string to_prometheus_text(const MonitorMetrics& metrics);

/// Accumulates the monitor's ticks into MonitorMetrics: the adapters' windows, staleness and
/// alarms as the health monitor saw them, alarm counts since the start.
class MetricsCollector {
 public:
  MetricsCollector(std::string bench, std::string rig_serial) {
    metrics_.bench = std::move(bench);
    metrics_.rig_serial = std::move(rig_serial);
  }

  /// Names an adapter's camera model: its latencies are then frame ages.
  void set_camera(const std::string& adapter, const std::string& model) { cameras_[adapter] = model; }
  /// One second of the monitor: `health` is tick()'s answer.
  void update(const HealthMonitor& monitor, const std::vector<AdapterHealth>& health);
  void set_dropped_frames(const std::string& adapter, std::uint64_t total);
  /// The rig's clock sync now (ClockSyncMetricsSource); its residual is the last one update() saw.
  void set_sync(ClockSyncMetrics sync);

  [[nodiscard]] const MonitorMetrics& metrics() const { return metrics_; }

 private:
  AdapterMetrics& adapter(const std::string& name);

  MonitorMetrics metrics_;
  std::map<std::string, std::string> cameras_;
  std::optional<double> last_residual_s_;
};

}  // namespace timerig::procedures::monitor
