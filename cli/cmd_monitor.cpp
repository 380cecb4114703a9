// `timerig monitor --bench FILE [--duration D] [--json-lines FILE]`: 1 Hz health lines per adapter
// with watchdog alarms. On a simulated bench the adapters are its mock pipeline and, with a `rig:`
// section, the sim rig's clock sync, and time is simulated (a minute of monitoring takes
// milliseconds). On a bench with real devices they are the bench camera (per-frame arrival minus
// driver stamp) and the rig's clock sync, in host time. Exit 1 when any alarm was raised.

#include <fstream>
#include <optional>

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "procedures/conditions/mock_pipeline.hpp"
#include "procedures/live_adapters/camera_latency_feed.hpp"
#include "procedures/live_adapters/rig_sync_probe.hpp"
#include "procedures/monitor/health_monitor.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sync/make_estimator.hpp"

namespace timerig::cli {

namespace {
// The rig exchanges on the default schedule, as `timerig sync` does (bursts several times a
// second), so its adapter goes stale only after many missed replies.
constexpr Duration kSyncStaleAfter = seconds(3);
}  // namespace

void register_monitor(CLI::App& app, Runner& run) {
  struct Options {
    SessionOptions session;
    std::string duration = "60s";
    std::string json_lines;
    std::optional<double> budget_ms;
  };
  auto options = std::make_shared<Options>();
  options->session.conditions = "live";
  auto* sub = app.add_subcommand("monitor", "Live health: 1 Hz latency, staleness and sync lines with alarms");
  add_session_options(*sub, options->session);
  sub->add_option("--duration", options->duration, "How long to monitor")->capture_default_str();
  sub->add_option("--json-lines", options->json_lines, "Also write one JSON object per adapter and second here");
  sub->add_option("--budget-ms", options->budget_ms, "p99 budget the watchdog compares against");
  sub->callback([options, &run] {
    run = [options] {
      return guarded([&] {
        auto session = open_session(options->session);
        const auto& bench = session->bench();
        const Duration duration = parse_duration(options->duration, "--duration");
        std::optional<config::ConfigNode> settings;
        if (const auto procs = bench.root().optional_child("procedures")) {
          settings = procs->optional_child("monitor");
        }
        auto config = monitor::MonitorConfig::parse(settings);
        if (options->budget_ms) {
          config.budget_p99_ms = options->budget_ms;
        }
        std::ofstream jsonl;
        if (!options->json_lines.empty()) {
          jsonl.open(options->json_lines);
          if (!jsonl) {
            throw BadInput("--json-lines: cannot write " + options->json_lines);
          }
        }
        auto& rt = session->runtime();
        auto* real = dynamic_cast<RealRuntime*>(&rt);
        // Declared before the rig: the rig's sync observers feed it until the rig is gone.
        std::optional<monitor::HealthMonitor> health_slot;
        // The rig says hello before the clock starts, so the first second is not spent connecting.
        std::unique_ptr<rig::host::RigDevice> rig;
        if (bench.has("rig")) {
          rig = rig::host::open_rig(bench, rt, rig::make_clock_sync_estimator("robust"));
        }
        const HostTime start = rt.now();
        auto& health = health_slot.emplace(config, start);
        std::vector<std::string> names;
        std::unique_ptr<conditions::MockLatencyPipeline> pipeline;
        std::unique_ptr<live::CameraLatencyFeed> camera;
        if (session->world() != nullptr) {
          // The mock pipeline is the simulated bench's publishing adapter.
          const std::size_t index = health.add_adapter("pipeline");
          names.emplace_back("pipeline");
          pipeline = std::make_unique<conditions::MockLatencyPipeline>(
              *session->world(), conditions::pipeline_from_bench(bench), std::nullopt,
              [&health, index](const conditions::Delivery& d) {
                health.observe(index, d.published, d.published - d.measured);
              });
          pipeline->run_until(sim::to_sim(start + duration));
        } else if (bench.has("camera") && real != nullptr) {
          const std::size_t index = health.add_adapter("camera");
          names.emplace_back("camera");
          camera = std::make_unique<live::CameraLatencyFeed>(
              bench, *real,
              [&health, index](const live::FrameLatency& f) { health.observe(index, f.arrival, f.latency); });
        }
        std::unique_ptr<live::RigSyncProbe> sync_probe;
        if (rig) {
          // Its window holds the exchanges' round trips; its staleness is the time since the last reply.
          const std::size_t index = health.add_adapter(
              "rig-sync", nullptr, monitor::AdapterOptions{.checks_budget = false, .stale_after = kSyncStaleAfter});
          sync_probe = std::make_unique<live::RigSyncProbe>(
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
        const bool quiet = verbosity().quiet;
        if (!quiet) {
          fmt::print("monitoring {} for {:g} s ({}): {}{}\n", bench.name(), to_seconds(duration),
                     rt.simulated() ? "simulated time" : "host time", fmt::join(names, ", "),
                     rig ? "" : "; no sync estimator on this bench");
        }
        for (HostTime t = start + seconds(1); t <= start + duration && !rt.stop_requested(); t += seconds(1)) {
          rt.wait_until(t);
          if (rig) {
            rig->ensure_connected();
          }
          for (const auto& h : health.tick(t)) {
            if (!quiet) {
              fmt::print("{}\n", h.to_line());
            }
            if (jsonl.is_open()) {
              jsonl << h.to_json().dump() << '\n';
            }
          }
        }
        if (rig) {
          rig->sync().stop();
        }
        if (camera) {
          camera->stop();
          if (!quiet) {
            fmt::print("camera {}: {} frame(s), {} without a driver stamp\n", camera->name(), camera->frames(),
                       camera->unstamped());
          }
        }
        if (!quiet) {
          fmt::print("{} alarm(s)\n", health.alarms_raised());
        }
        return health.alarms_raised() > 0 ? exit_code::out_of_limits : exit_code::ok;
      });
    };
  });
}

}  // namespace timerig::cli
