#include "procedures/monitor/monitor_procedure.hpp"

#include <memory>
#include <vector>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "procedures/conditions/conditions.hpp"
#include "procedures/live_adapters/rig_sync_probe.hpp"
#include "procedures/monitor/clock_sync_metrics.hpp"
#include "procedures/monitor/metrics_endpoint.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sync/sync_schedule.hpp"

namespace timerig::procedures::monitor {

namespace {
// The rig exchanges on the default schedule, as `timerig sync` does (bursts several times a
// second), so its adapter goes stale only after many missed replies.
constexpr Duration kSyncStaleAfter = seconds(3);
}  // namespace

Result run(Session& session, const Options& options) {
  namespace hm = timerig::procedures::monitor;
  const auto& bench = session.bench();
  const Duration duration = options.duration;
  const auto say = [&options](const std::string& line) {
    if (options.say) {
      options.say(line);
    }
  };
  std::optional<config::ConfigNode> settings;
  if (const auto procs = bench.root().optional_child("procedures")) {
    settings = procs->optional_child("monitor");
  }
  auto config = hm::MonitorConfig::parse(settings);
  // Under `loaded` (a real bench) the host is loaded for as long as the monitor runs.
  procedures::conditions::ConditionsScope conditions(session, "monitor");
  if (options.budget_ms) {
    config.budget_p99_ms = options.budget_ms;
  }
  auto& rt = session.runtime();
  // Declared before the rig: the rig's sync observers feed it until the rig is gone.
  std::optional<hm::HealthMonitor> health_slot;
  // The rig says hello before the clock starts, so the first second is not spent connecting.
  rig::host::RigDevice* rig = bench.has("rig") ? &session.rig() : nullptr;
  // The rig's sync observers below feed this run's locals: the sync stops however the run ends
  // (the session keeps the rig).
  struct StopSync {
    rig::host::RigDevice* rig;
    ~StopSync() {
      if (rig != nullptr) {
        rig->sync().stop();
      }
    }
  } stop_sync{rig};
  const HostTime start = rt.now();
  auto& health = health_slot.emplace(config, start);
  std::vector<std::string> names;
  // The bench's message pipeline is its publishing adapter, named for its source ("pipeline" on a
  // simulated bench, "camera" on a real one).
  drivers::pipeline::MessagePipeline* pipeline = session.has_pipeline() ? &session.pipeline() : nullptr;
  if (pipeline) {
    const std::size_t index = health.add_adapter(pipeline->source());
    names.emplace_back(pipeline->source());
    pipeline->start(
        start + duration,
        [&health, index](const drivers::pipeline::Delivery& d) {
          health.observe(index, d.published, d.published - d.measured);
        },
        std::nullopt);
  }
  // Stops the pipeline however the run ends: its sink feeds this run's locals.
  struct StopPipeline {
    drivers::pipeline::MessagePipeline* pipeline;
    ~StopPipeline() {
      if (pipeline != nullptr) {
        pipeline->stop();
      }
    }
  } stop_pipeline{pipeline};
  std::unique_ptr<procedures::live_adapters::RigSyncProbe> sync_probe;
  if (rig) {
    // Its window holds the exchanges' round trips; its staleness is the time since the last reply.
    const std::size_t index = health.add_adapter(
        "rig-sync", nullptr, hm::AdapterOptions{.checks_budget = false, .stale_after = kSyncStaleAfter});
    sync_probe = std::make_unique<procedures::live_adapters::RigSyncProbe>(
        rig->sync(), [&health, index](HostTime t4, Duration rtt) { health.observe(index, t4, rtt); });
    health.set_sync_probe(index, sync_probe->probe());
    names.emplace_back("rig-sync");
    rig->sync().start(rig::kDefaultSyncSchedule);
  }
  if (names.empty()) {
    throw BadInput(bench.file() +
                   ": nothing to monitor: a real bench needs a camera: or rig: section (a simulated one "
                   "always has its mock pipeline)");
  }
  std::optional<hm::MetricsEndpoint> metrics;
  std::optional<hm::ClockSyncMetricsSource> sync_metrics;
  if (!options.metrics.empty()) {
    metrics.emplace(options.metrics, bench.name(), rig ? rig->client().identity().serial : "");
    if (rig) {
      sync_metrics.emplace(*rig);
    }
    if (pipeline && !pipeline->camera_model().empty()) {
      metrics->collector().set_camera(pipeline->source(), pipeline->camera_model());
    }
    say(fmt::format("metrics: {}", metrics->url()));
  }
  say(fmt::format("monitoring {} for {:g} s ({}): {}{}", bench.name(), to_seconds(duration),
                  rt.simulated() ? "simulated time" : "host time", fmt::join(names, ", "),
                  rig ? "" : "; no sync estimator on this bench"));
  for (HostTime t = start + seconds(1); t <= start + duration && !rt.stop_requested(); t += seconds(1)) {
    rt.wait_until(t);
    if (rig) {
      rig->ensure_connected();
    }
    const auto ticks = health.tick(t);
    for (const auto& h : ticks) {
      if (options.on_health) {
        options.on_health(h);
      }
    }
    if (metrics) {
      auto& c = metrics->collector();
      c.update(health, ticks);
      if (pipeline) {
        c.set_dropped_frames(pipeline->source(), pipeline->counters().lost);
      }
      if (sync_metrics) {
        c.set_sync(sync_metrics->at(t));
      }
      metrics->publish_and_pace(t - start);
    }
  }
  if (rig) {
    rig->sync().stop();
  }
  if (pipeline) {
    pipeline->stop();
    if (const auto line = pipeline->summary(); !line.empty()) {
      say(line);
    }
  }
  say(fmt::format("{} alarm(s)", health.alarms_raised()));
  return Result{health.alarms_raised()};
}

}  // namespace timerig::procedures::monitor
