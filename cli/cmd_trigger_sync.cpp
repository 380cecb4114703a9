// `timerig trigger-sync`: camera hardware trigger from the rig, frames matched to triggers, camera
// clock fitted to canonical time, trigger -> exposure delay and jitter.

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"

namespace timerig::cli {

void register_trigger_sync(CLI::App& app, Runner& run) {
  struct Options {
    SessionOptions session;
    procedures::trigger_sync::TriggerSyncOptions procedure;
    double max_latency_ms = 40.0;
  };
  auto options = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "trigger-sync", "Fire the camera trigger from the rig; match frames; fit the camera clock; trigger delay");
  add_session_options(*sub, options->session);
  sub->add_option("--triggers", options->procedure.triggers, "Number of trigger pulses")->capture_default_str();
  sub->add_option("--rate-hz", options->procedure.rate_hz, "Trigger rate")->capture_default_str();
  sub->add_option("--max-latency-ms", options->max_latency_ms, "Longest plausible trigger -> frame arrival")
      ->capture_default_str();
  sub->callback([options, &run] {
    run = [options] {
      auto session = open_session(options->session);
      auto o = options->procedure;
      o.match.max_latency = from_milliseconds(options->max_latency_ms);
      const auto record = procedures::trigger_sync::run(*session, o);
      write_outputs(record, *session);
      return exit_code_for(record);
    };
  });
}

}  // namespace timerig::cli
