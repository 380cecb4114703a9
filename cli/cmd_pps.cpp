// `timerig pps`: PPS characterization, the rig oscillator against GPS, and the sync truth check.

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "procedures/pps/pps_procedure.hpp"

namespace timerig::cli {

void register_pps(CLI::App& app, Runner& run) {
  struct Options {
    SessionOptions session;
    std::string duration = "600s";
    bool apply_asymmetry = false;
    double guard_tolerance_us = 1000.0;
    std::string estimator = "robust";
  };
  auto options = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "pps", "PPS period, jitter, missed/extra pulses; rig oscillator ppm and Allan deviation; sync truth check");
  add_session_options(*sub, options->session);
  sub->add_option("--duration", options->duration, "How long to record pulses (e.g. 600s, 10m)")->capture_default_str();
  sub->add_flag("--apply-asymmetry", options->apply_asymmetry,
                "Correct the ping-pong offset by the measured asymmetry and report the corrected residuals");
  sub->add_option("--estimator", options->estimator,
                  "Ping-pong estimator checked against PPS truth (robust, lowpass, px4, min-rtt)")
      ->capture_default_str();
  sub->add_option("--guard-tolerance-us", options->guard_tolerance_us,
                  "Pulse-rate guard: accepted deviation from a whole number of seconds")
      ->capture_default_str();
  sub->callback([options, &run] {
    run = [options] {
      auto session = open_session(options->session);
      procedures::pps::PpsOptions o;
      o.duration = parse_duration(options->duration, "--duration");
      o.apply_asymmetry = options->apply_asymmetry;
      o.estimator = options->estimator;
      if (!(options->guard_tolerance_us > 0)) {
        throw BadInput(fmt::format("--guard-tolerance-us: got {}, expected a number > 0", options->guard_tolerance_us));
      }
      o.guard.tolerance_ns = options->guard_tolerance_us * 1e3;
      const auto record = procedures::pps::run(*session, o);
      write_outputs(record, *session);
      return exit_code_for(record);
    };
  });
}

}  // namespace timerig::cli
