// `timerig monitor --bench FILE [--duration D] [--json-lines FILE]`: 1 Hz health lines per adapter
// with watchdog alarms (procedures/monitor). Exit 1 when any alarm was raised.

#include <cstdio>
#include <fstream>
#include <optional>

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "procedures/monitor/monitor_procedure.hpp"

namespace timerig::cli {

void register_monitor(CLI::App& app, Runner& run) {
  struct Options {
    SessionOptions session;
    std::string duration = "60s";
    std::string json_lines;
    std::optional<double> budget_ms;
    std::string metrics;
  };
  auto options = std::make_shared<Options>();
  options->session.conditions = "live";
  auto* sub = app.add_subcommand("monitor", "Live health: 1 Hz latency, staleness and sync lines with alarms");
  add_session_options(*sub, options->session);
  sub->add_option("--duration", options->duration, "How long to monitor")->capture_default_str();
  sub->add_option("--json-lines", options->json_lines, "Also write one JSON object per adapter and second here");
  sub->add_option("--budget-ms", options->budget_ms, "p99 budget the watchdog compares against");
  sub->add_option("--metrics", options->metrics,
                  "Serve Prometheus metrics on http://HOST:PORT/metrics; the monitor then keeps to wall-clock time, "
                  "also on a simulated bench");
  sub->callback([options, &run] {
    run = [options] {
      return guarded([&] {
        auto session = open_session(options->session);
        procedures::monitor::Options o;
        o.duration = parse_duration(options->duration, "--duration");
        o.budget_ms = options->budget_ms;
        o.metrics = options->metrics;
        std::ofstream jsonl;
        if (!options->json_lines.empty()) {
          jsonl.open(options->json_lines);
          if (!jsonl) {
            throw BadInput("--json-lines: cannot write " + options->json_lines);
          }
        }
        const bool quiet = verbosity().quiet;
        o.on_health = [&](const procedures::monitor::AdapterHealth& h) {
          if (!quiet) {
            fmt::print("{}\n", h.to_line());
          }
          if (jsonl.is_open()) {
            jsonl << h.to_json().dump() << '\n';
          }
        };
        if (!quiet) {
          o.say = [](const std::string& line) {
            fmt::print("{}\n", line);
            std::fflush(stdout);  // a script waiting for the metrics URL reads it while the monitor runs
          };
        }
        const auto result = procedures::monitor::run(*session, o);
        return result.alarms > 0 ? exit_code::out_of_limits : exit_code::ok;
      });
    };
  });
}

}  // namespace timerig::cli
