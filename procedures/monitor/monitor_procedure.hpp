#pragma once
// `timerig monitor`: 1 Hz health lines per adapter with watchdog alarms. On a simulated bench the
// adapters are its mock pipeline and, with a `rig:` section, the sim rig's clock sync, and time is
// simulated (a minute of monitoring takes milliseconds). On a bench with real devices they are the
// bench camera (per-frame arrival minus driver stamp) and the rig's clock sync, in host time.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "procedures/monitor/health_monitor.hpp"
#include "session/session.hpp"

namespace timerig::procedures::monitor {

struct Options {
  Duration duration = seconds(60);
  /// p99 budget the watchdog compares against (else the bench's `procedures.monitor.budget_p99_ms`).
  std::optional<double> budget_ms;
  /// HOST:PORT to serve Prometheus metrics on (`/metrics`); the loop then keeps to wall-clock time,
  /// also on a simulated bench. Empty: no server.
  std::string metrics;
  /// Every adapter's health, once a second.
  std::function<void(const timerig::procedures::monitor::AdapterHealth&)> on_health;
  /// What is being monitored and how it ended, one line each (nothing when unset).
  std::function<void(const std::string&)> say;
};

struct Result {
  std::uint64_t alarms = 0;
};

Result run(Session& session, const Options& options);

}  // namespace timerig::procedures::monitor
