#include "procedures/monitor/health_monitor.hpp"

#include <cmath>

#include <fmt/format.h>

#include "procedures/conditions/mann_kendall.hpp"

namespace timerig::procedures::monitor {

MonitorConfig MonitorConfig::parse(const std::optional<config::ConfigNode>& node) {
  MonitorConfig c;
  if (!node) {
    return c;
  }
  node->expect_map("a monitor map {window_s, budget_p99_ms, approach_fraction, stale_after_ms, residual_sigmas}");
  node->expect_keys({"window_s", "budget_p99_ms", "approach_fraction", "stale_after_ms", "residual_sigmas"});
  c.window = from_seconds(node->number_or("window_s", 10, {1.0, 3600.0}));
  if (node->has("budget_p99_ms")) {
    c.budget_p99_ms = node->number("budget_p99_ms", config::Range::positive());
  }
  c.approach_fraction = node->number_or("approach_fraction", c.approach_fraction, {0.0, 1.0, true, false});
  c.stale_after = from_milliseconds(node->number_or("stale_after_ms", 500, config::Range::positive()));
  c.residual_sigmas = node->number_or("residual_sigmas", c.residual_sigmas, config::Range::positive());
  return c;
}

nlohmann::json AdapterHealth::to_json() const {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  nlohmann::json j = {{"t_s", t_s},
                      {"adapter", adapter},
                      {"n", n},
                      {"p50_ms", opt(p50_ms)},
                      {"p99_ms", opt(p99_ms)},
                      {"staleness_ms", opt(staleness_ms)},
                      {"alarms", alarms}};
  if (sync) {
    j["sync"] = {
        {"residual_us", sync->residual_us}, {"uncertainty_us", sync->uncertainty_us}, {"converged", sync->converged}};
    if (sync->allowance_us) {
      j["sync"]["allowance_us"] = *sync->allowance_us;
    }
  }
  return j;
}

std::string AdapterHealth::to_line() const {
  auto ms = [](const std::optional<double>& v) { return v ? fmt::format("{:.2f}", *v) : std::string("-"); };
  std::string line = fmt::format("{:8.1f}s {:<12} n={:<5} p50={} ms p99={} ms stale={} ms", t_s, adapter, n, ms(p50_ms),
                                 ms(p99_ms), ms(staleness_ms));
  if (sync) {
    line += fmt::format(" sync residual={:.1f} us ±{:.1f} us{}{}", sync->residual_us, sync->uncertainty_us,
                        sync->allowance_us ? fmt::format(" (path {:.0f} us)", *sync->allowance_us) : std::string(),
                        sync->converged ? "" : " (not converged)");
  }
  for (const auto& a : alarms) {
    line += "  ALARM: " + a;
  }
  return line;
}

HealthMonitor::HealthMonitor(MonitorConfig config, HostTime start) : config_(config), start_(start) {}

std::size_t HealthMonitor::add_adapter(std::string name, SyncProbe sync, AdapterOptions options) {
  Adapter a;
  a.name = std::move(name);
  a.sync = std::move(sync);
  a.options = options;
  a.seconds.emplace_back();
  adapters_.push_back(std::move(a));
  return adapters_.size() - 1;
}

std::vector<std::string> HealthMonitor::watchdogs(std::size_t adapter) const {
  const auto& a = adapters_.at(adapter);
  std::vector<std::string> out;
  if (a.options.checks_budget && config_.budget_p99_ms) {
    out.emplace_back("p99_budget");
  }
  out.emplace_back("stale");
  if (a.sync) {
    out.emplace_back("sync_residual");
    out.emplace_back("sync_trend");
  }
  return out;
}

void HealthMonitor::observe(std::size_t adapter, HostTime published, Duration latency) {
  auto& a = adapters_.at(adapter);
  a.seconds.back().add(latency);
  ++a.total_n;
  a.total_latency_ns += static_cast<long double>(latency.count());
  if (!a.last_publish || published > *a.last_publish) {
    a.last_publish = published;
  }
}

void HealthMonitor::rotate(Adapter& a, HostTime) {
  const auto slots = static_cast<std::size_t>(std::max<std::int64_t>(1, config_.window / seconds(1)));
  a.seconds.emplace_back();
  while (a.seconds.size() > slots) {  // the window: the seconds before plus the one now filling
    a.seconds.pop_front();
  }
}

std::vector<AdapterHealth> HealthMonitor::tick(HostTime now) {
  std::vector<AdapterHealth> out;
  for (auto& a : adapters_) {
    AdapterHealth h;
    h.adapter = a.name;
    h.t_s = to_seconds(now - start_);
    stats::LatencyHistogram window;
    for (const auto& s : a.seconds) {
      window.merge(s);
    }
    h.n = window.count();
    h.total_n = a.total_n;
    h.total_latency_s = static_cast<double>(a.total_latency_ns * 1e-9L);
    if (!window.empty()) {
      h.p50_ms = window.quantile_ns(0.5) * 1e-6;
      h.p99_ms = window.quantile_ns(0.99) * 1e-6;
    }
    if (a.last_publish) {
      h.staleness_ms = to_milliseconds(now - *a.last_publish);
    }
    if (a.options.checks_budget && config_.budget_p99_ms && h.p99_ms &&
        *h.p99_ms >= config_.approach_fraction * *config_.budget_p99_ms) {
      h.alarms.push_back(fmt::format("p99 {:.2f} ms {} the {:.2f} ms budget", *h.p99_ms,
                                     *h.p99_ms > *config_.budget_p99_ms ? "exceeds" : "approaches",
                                     *config_.budget_p99_ms));
      h.alarm_kinds.emplace_back("p99_budget");
    }
    const Duration stale_after = a.options.stale_after.value_or(config_.stale_after);
    if ((h.staleness_ms && *h.staleness_ms > to_milliseconds(stale_after)) ||
        (!a.last_publish && now - start_ > stale_after)) {
      h.alarms.push_back(h.staleness_ms ? fmt::format("publisher stale for {:.0f} ms", *h.staleness_ms)
                                        : std::string("publisher has not published"));
      h.alarm_kinds.emplace_back("stale");
    }
    if (a.sync) {
      h.sync = a.sync();
      if (h.sync) {
        a.residuals.push_back(std::abs(h.sync->residual_us));
        while (a.residuals.size() > config_.residual_trend_points) {
          a.residuals.pop_front();
        }
        const double allowance = h.sync->allowance_us.value_or(0.0);
        const bool outside =
            h.sync->converged && h.sync->uncertainty_us > 0 &&
            std::abs(h.sync->residual_us) > config_.residual_sigmas * h.sync->uncertainty_us + allowance;
        const auto trend = procedures::conditions::mann_kendall({a.residuals.begin(), a.residuals.end()});
        const bool growing = a.residuals.size() >= config_.residual_trend_points && trend.p_value < 0.01 && trend.s > 0;
        if (outside) {
          h.alarms.push_back(fmt::format(
              "sync residual {:.1f} us beyond {} sigma ({:.1f} us){}", h.sync->residual_us, config_.residual_sigmas,
              h.sync->uncertainty_us,
              h.sync->allowance_us ? fmt::format(" + {:.1f} us path allowance", allowance) : std::string()));
          h.alarm_kinds.emplace_back("sync_residual");
        } else if (growing) {
          h.alarms.push_back(fmt::format("sync residuals growing (Mann-Kendall p = {:.2g})", trend.p_value));
          h.alarm_kinds.emplace_back("sync_trend");
        }
      }
    }
    alarms_raised_ += h.alarms.size();
    rotate(a, now);
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace timerig::procedures::monitor
