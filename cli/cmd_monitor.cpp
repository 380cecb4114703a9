// `timerig monitor --bench FILE [--duration D] [--json-lines FILE]`: 1 Hz health lines per adapter
// with watchdog alarms. On a simulated bench the adapters are its mocks and time is simulated (a
// minute of monitoring takes milliseconds); exit 1 when any alarm was raised.

#include <fstream>

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "procedures/conditions/mock_pipeline.hpp"
#include "procedures/monitor/health_monitor.hpp"

namespace timerig::cli {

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
        const Duration duration = parse_duration(options->duration, "--duration");
        std::optional<config::ConfigNode> settings;
        if (const auto procs = session->bench().root().optional_child("procedures")) {
          settings = procs->optional_child("monitor");
        }
        auto config = monitor::MonitorConfig::parse(settings);
        if (options->budget_ms) {
          config.budget_p99_ms = options->budget_ms;
        }
        if (session->world() == nullptr) {
          throw BadInput(session->bench().file() +
                         ": monitor has no live adapters for real devices in this build; use a simulated bench");
        }
        auto& rt = session->runtime();
        const HostTime start = rt.now();
        monitor::HealthMonitor health(config, start);
        // The mock pipeline is the bench's one publishing adapter; sync estimators join when the
        // rig's sync procedure provides one.
        const std::size_t camera = health.add_adapter("pipeline");
        conditions::MockLatencyPipeline pipeline(
            *session->world(), conditions::pipeline_from_bench(session->bench()), std::nullopt,
            [&](const conditions::Delivery& d) { health.observe(camera, d.published, d.published - d.measured); });
        pipeline.run_until(sim::to_sim(start + duration));
        std::ofstream jsonl;
        if (!options->json_lines.empty()) {
          jsonl.open(options->json_lines);
          if (!jsonl) {
            throw BadInput("--json-lines: cannot write " + options->json_lines);
          }
        }
        const bool quiet = verbosity().quiet;
        if (!quiet) {
          fmt::print("monitoring {} for {} s (simulated time); no sync estimator on this bench\n",
                     session->bench().name(), to_seconds(duration));
        }
        for (HostTime t = start + seconds(1); t <= start + duration; t += seconds(1)) {
          rt.wait_until(t);
          for (const auto& h : health.tick(t)) {
            if (!quiet) {
              fmt::print("{}\n", h.to_line());
            }
            if (jsonl.is_open()) {
              jsonl << h.to_json().dump() << '\n';
            }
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
