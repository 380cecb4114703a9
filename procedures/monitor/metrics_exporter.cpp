#include "procedures/monitor/metrics_exporter.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <fmt/format.h>

namespace timerig::procedures::monitor {

namespace {

using Labels = std::vector<std::pair<std::string, std::string>>;

std::string escape_label(const std::string& value) {
  std::string out;
  for (const char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string number(double v) {
  if (std::isnan(v)) {
    return "NaN";
  }
  if (std::isinf(v)) {
    return v > 0 ? "+Inf" : "-Inf";
  }
  return fmt::format("{}", v);
}

/// One metric family: HELP and TYPE, then its samples.
class Family {
 public:
  Family(std::string name, std::string type, std::string help)
      : name_(std::move(name)), type_(std::move(type)), help_(std::move(help)) {}

  void sample(const Labels& labels, double value, const std::string& suffix = "") {
    std::string line = name_ + suffix;
    if (!labels.empty()) {
      line += '{';
      for (std::size_t i = 0; i < labels.size(); ++i) {
        line += fmt::format("{}{}=\"{}\"", i == 0 ? "" : ",", labels[i].first, escape_label(labels[i].second));
      }
      line += '}';
    }
    samples_ += line + ' ' + number(value) + '\n';
  }

  void summary(const Labels& labels, const SummaryMetric& s) {
    for (const auto& [q, v] : s.quantiles) {
      Labels with = labels;
      with.emplace_back("quantile", number(q));
      sample(with, v);
    }
    sample(labels, s.sum_s, "_sum");
    sample(labels, static_cast<double>(s.count), "_count");
  }

  /// Nothing when the family has no sample (a bench without a rig has no clock series).
  void write(std::string& out) const {
    if (samples_.empty()) {
      return;
    }
    out += fmt::format("# HELP {} {}\n# TYPE {} {}\n", name_, help_, name_, type_);
    out += samples_;
  }

 private:
  std::string name_;
  std::string type_;
  std::string help_;
  std::string samples_;
};

}  // namespace

std::string to_prometheus_text(const MonitorMetrics& m) {
  Labels base = {{"bench", m.bench}};
  if (!m.rig_serial.empty()) {
    base.emplace_back("rig_serial", m.rig_serial);
  }
  Family frame_age("timerig_frame_age_seconds", "summary",
                   "Age of camera frames at publication (publish - measure time): quantiles over the monitor window");
  Family dropped("timerig_frames_dropped_total", "counter", "Camera frames that never reached the host");
  Family round_trip("timerig_clock_sync_round_trip_seconds", "summary",
                    "Round trip of the clock-sync exchanges: quantiles over the monitor window");
  Family staleness("timerig_adapter_staleness_seconds", "gauge", "Time since the adapter last published");
  Family messages("timerig_adapter_messages_total", "counter", "Messages the adapter published");
  Family alarm("timerig_watchdog_alarm", "gauge", "1 while the watchdog alarms on the adapter, else 0");
  Family alarms_total("timerig_watchdog_alarms_total", "counter", "Seconds in which the watchdog alarmed");
  for (const auto& a : m.adapters) {
    Labels labels = base;
    labels.emplace_back("adapter", a.adapter);
    if (a.camera_model) {
      Labels camera = labels;
      camera.emplace_back("camera_model", *a.camera_model);
      frame_age.summary(camera, a.latency);
      if (a.dropped_frames_total) {
        dropped.sample(camera, static_cast<double>(*a.dropped_frames_total));
      }
    } else if (m.sync && a.alarms.count("sync_residual") != 0) {
      round_trip.summary(labels, a.latency);
    }
    if (a.staleness_s) {
      staleness.sample(labels, *a.staleness_s);
    }
    messages.sample(labels, static_cast<double>(a.messages_total));
    for (const auto& [kind, on] : a.alarms) {
      Labels with = labels;
      with.emplace_back("alarm", kind);
      alarm.sample(with, on ? 1.0 : 0.0);
      const auto total = a.alarms_total.find(kind);
      alarms_total.sample(with, static_cast<double>(total == a.alarms_total.end() ? 0 : total->second));
    }
  }
  Family offset("timerig_clock_offset_seconds", "gauge",
                "Rig clock minus host clock, as the clock sync estimates it now");
  Family uncertainty("timerig_clock_offset_uncertainty_seconds", "gauge",
                     "One-sigma uncertainty of the clock offset estimate (path asymmetry not included)");
  Family error_bound("timerig_clock_offset_error_bound_seconds", "gauge",
                     "Bound on the clock offset error that holds whatever the path asymmetry");
  Family converged("timerig_clock_sync_converged", "gauge", "1 once the clock sync estimate is converged, else 0");
  Family exchanges("timerig_clock_sync_exchanges_total", "counter", "Clock-sync exchanges that came back");
  Family rejected("timerig_clock_sync_rejected_exchanges_total", "counter",
                  "Clock-sync exchanges the estimator rejected as outliers");
  Family resets("timerig_clock_sync_resets_total", "counter", "Rig resets the clock sync started over after");
  Family residual("timerig_clock_sync_residual_seconds", "gauge",
                  "Last checked exchange's offset sample minus the estimate's prediction");
  if (m.sync) {
    const auto& s = *m.sync;
    offset.sample(base, s.offset_s);
    uncertainty.sample(base, s.uncertainty_s);
    if (s.error_bound_s) {
      error_bound.sample(base, *s.error_bound_s);
    }
    converged.sample(base, s.converged ? 1.0 : 0.0);
    exchanges.sample(base, static_cast<double>(s.exchanges_total));
    rejected.sample(base, static_cast<double>(s.rejected_total));
    resets.sample(base, static_cast<double>(s.resets_total));
    if (s.residual_s) {
      residual.sample(base, *s.residual_s);
    }
  }
  std::string out;
  for (const Family* f : {&frame_age, &dropped, &round_trip, &staleness, &messages, &alarm, &alarms_total, &offset,
                          &uncertainty, &error_bound, &converged, &exchanges, &rejected, &resets, &residual}) {
    f->write(out);
  }
  return out;
}

AdapterMetrics& MetricsCollector::adapter(const std::string& name) {
  for (auto& a : metrics_.adapters) {
    if (a.adapter == name) {
      return a;
    }
  }
  metrics_.adapters.push_back({});
  metrics_.adapters.back().adapter = name;
  return metrics_.adapters.back();
}

void MetricsCollector::update(const HealthMonitor& monitor, const std::vector<AdapterHealth>& health) {
  for (std::size_t i = 0; i < health.size(); ++i) {
    const auto& h = health[i];
    auto& a = adapter(h.adapter);
    if (const auto camera = cameras_.find(h.adapter); camera != cameras_.end()) {
      a.camera_model = camera->second;
    }
    a.latency.quantiles.clear();
    if (h.p50_ms && h.p99_ms) {
      a.latency.quantiles = {{0.5, *h.p50_ms * 1e-3}, {0.99, *h.p99_ms * 1e-3}};
    }
    a.latency.count = h.total_n;
    a.latency.sum_s = h.total_latency_s;
    a.messages_total = h.total_n;
    a.staleness_s = h.staleness_ms ? std::optional<double>(*h.staleness_ms * 1e-3) : std::nullopt;
    for (const auto& kind : monitor.watchdogs(i)) {
      const bool on = std::find(h.alarm_kinds.begin(), h.alarm_kinds.end(), kind) != h.alarm_kinds.end();
      a.alarms[kind] = on;
      a.alarms_total[kind] += on ? 1 : 0;
    }
    if (h.sync) {
      last_residual_s_ = h.sync->residual_us * 1e-6;
    }
  }
}

void MetricsCollector::set_sync(ClockSyncMetrics sync) {
  sync.residual_s = last_residual_s_;
  metrics_.sync = sync;
}

void MetricsCollector::set_dropped_frames(const std::string& adapter_name, std::uint64_t total) {
  adapter(adapter_name).dropped_frames_total = total;
}

}  // namespace timerig::procedures::monitor
