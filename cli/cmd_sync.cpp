// `timerig sync`: clock sync with the rig for a while, printing the estimate once a second.
//
//   timerig sync --bench FILE --duration 600s [--rate HZ] [--json-lines FILE] [--exchanges-csv FILE]

#include <fmt/format.h>
#include <fmt/os.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "procedures/clock_sync/clock_sync.hpp"
#include "rig/sync/exchange_csv.hpp"
#include "rig/sync/make_estimator.hpp"

namespace timerig::cli {

namespace {

struct SyncCliOptions {
  SessionOptions session;
  std::string duration = "600s";
  double rate_hz = rig::kDefaultSyncSchedule.rate_hz;
  int burst = rig::kDefaultSyncSchedule.burst;
  double acquisition_rate_hz = rig::host::kAcquisitionRateHz;
  std::string estimator = "robust";
  std::string json_lines;
  std::string exchanges_csv;
};

std::ofstream open_output(const std::string& path, const std::string& flag) {
  std::ofstream out(path);
  if (!out) {
    throw BadInput(fmt::format("{}: cannot write {}", flag, path));
  }
  return out;
}

int run_sync(const SyncCliOptions& o) {
  auto session = open_session(o.session);
  procedures::SyncOptions options;
  options.duration = parse_duration(o.duration, "--duration");
  options.rate_hz = o.rate_hz;
  options.burst = o.burst;
  options.acquisition_rate_hz = o.acquisition_rate_hz;
  options.estimator = o.estimator;
  std::ofstream json_lines;
  std::ofstream csv;
  if (!o.json_lines.empty()) {
    json_lines = open_output(o.json_lines, "--json-lines");
  }
  if (!o.exchanges_csv.empty()) {
    csv = open_output(o.exchanges_csv, "--exchanges-csv");
    csv << rig::kExchangesCsvHeader << '\n';
    options.on_exchange = [&csv](const procedures::ExchangeRow& x) {
      csv << x.t1_ns << ',' << x.t2_ticks << ',' << x.t3_ticks << ',' << x.t4_ns << '\n';
    };
  }
  const bool quiet = session->quiet();
  options.on_second = [&](const procedures::SyncSecond& s) {
    if (json_lines.is_open()) {
      json_lines << procedures::sync_second_json(s).dump() << '\n';
    }
    if (!quiet) {
      fmt::print("t={:8.1f} s  offset={:18.3f} us  drift={:+9.4f} ppm  +/-{:9.3f} us  bound {:>11}  {:<10}  rtt={}\n",
                 s.t_host_s, s.offset_us, s.drift_ppm, s.uncertainty_us,
                 s.error_bound_us ? fmt::format("{:.1f} us", *s.error_bound_us) : std::string("-"),
                 s.empty ? "no-data" : (s.converged ? "converged" : "settling"),
                 s.rtt_us ? fmt::format("{:.1f} us", *s.rtt_us) : std::string("-"));
    }
  };
  auto run = procedures::run_clock_sync(*session, options);
  const auto& sum = run.summary;
  if (!quiet) {
    fmt::print("exchanges {} (used {}, rejected {}), resets {}, converged after {}\n", sum.exchanges, sum.accepted,
               sum.rejected, sum.resets,
               sum.convergence_time_s ? fmt::format("{:.0f} s", *sum.convergence_time_s) : std::string("never"));
    if (sum.p99_error_us) {
      fmt::print(
          "vs simulator truth: p99 |error| {:.2f} us, max {:.2f} us, {} of {} converged seconds outside the "
          "band, {} above the error bound\n",
          *sum.p99_error_us, *sum.max_error_us, sum.band_violations, sum.band_checked, sum.bound_violations);
    }
  }
  write_outputs(run.record, *session);
  return exit_code_for(run.record);
}

}  // namespace

void register_sync(CLI::App& app, Runner& run) {
  auto o = std::make_shared<SyncCliOptions>();
  auto* sub =
      app.add_subcommand("sync", "Synchronise with the rig's clock; print offset, drift and uncertainty at 1 Hz");
  add_session_options(*sub, o->session);
  sub->add_option("--duration", o->duration, "How long to run (600s, 10m, ...)")->capture_default_str();
  sub->add_option("--rate", o->rate_hz, "Bursts of exchanges per second")->capture_default_str();
  sub->add_option("--burst", o->burst, "Exchanges per burst, 5 ms apart (the fastest of each is used)")
      ->capture_default_str();
  sub->add_option("--acquire-rate", o->acquisition_rate_hz,
                  "Exchanges per second until converged (start, after a rig reset); 0: always --rate")
      ->capture_default_str();
  sub->add_option("--estimator", o->estimator, "robust, lowpass, px4 or min-rtt")->capture_default_str();
  sub->add_option("--json-lines", o->json_lines, "Write one JSON object per second to FILE");
  sub->add_option("--exchanges-csv", o->exchanges_csv, "Write every exchange as t1_ns,t2_ticks,t3_ticks,t4_ns");
  sub->callback([o, &run] {
    o->session.verbose = verbosity().verbose;
    o->session.quiet = verbosity().quiet;
    run = [o] { return run_sync(*o); };
  });
}

}  // namespace timerig::cli
