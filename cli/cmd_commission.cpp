// `timerig commission --bench FILE --airframe FILE [--db URL] [--yes]`: steps every motor of an
// airframe, fits its time constants, writes one record and stores the per-unit values.

#include <unistd.h>

#include <iostream>

#include <fmt/format.h>

#include "calibration/store.hpp"
#include "cli/cli_common.hpp"
#include "cli/cmd_commission.hpp"
#include "cli/commands.hpp"
#include "core/config/airframe.hpp"
#include "core/errors.hpp"
#include "procedures/commission/commission.hpp"

namespace timerig::cli {

namespace {

struct CommissionCli {
  SessionOptions session;
  std::string airframe;
  std::string db_url;
  bool yes = false;
};

// Motors are about to spin: the operator says so on the command line or at the terminal.
void confirm(const config::Airframe& af, bool yes) {
  if (yes) {
    return;
  }
  if (::isatty(STDIN_FILENO) == 0) {
    throw BadInput(fmt::format("commission: {} motor(s) of '{}' will spin up to throttle {:.2f}; confirm with --yes",
                               af.motors().size(), af.name(), af.limits().throttle_max));
  }
  fmt::print(stderr,
             "{} motor(s) of '{}' will spin up to throttle {:.2f}. Propellers removed or airframe secured? [y/N] ",
             af.motors().size(), af.name(), af.limits().throttle_max);
  std::string answer;
  std::getline(std::cin, answer);
  if (answer != "y" && answer != "yes") {
    throw BadInput("commission: not confirmed, nothing was commanded");
  }
}

struct Outcome {
  std::string record_path;
  std::string summary;
  int exit_code = 0;
};

Outcome commission(const SessionOptions& session_options, const std::string& airframe_path, const std::string& db_url,
                   bool yes) {
  const auto airframe = config::Airframe::load(airframe_path);
  auto session = open_session(session_options);
  confirm(airframe, yes);
  std::unique_ptr<calibration::Store> store;
  if (!db_url.empty()) {
    store = calibration::open_store(db_url);  // before any motor turns: a bad URL fails fast
  }
  // Ctrl-C makes the runtime stop (main's StopSignals): the procedure commands zero at its next tick.
  record::Record rec = procedures::commission::run(*session, airframe, store.get());
  // The record is on disk before the store sees it: a store failure loses no measurement. Once
  // stored, it is written again with the units that moved since their last commissioning.
  Outcome out;
  out.record_path = write_outputs(rec, *session);
  std::optional<calibration::ImportResult> imported;
  if (store) {
    imported = procedures::commission::store_results(*store, rec);
    rewrite_record_files(rec, out.record_path);
  }
  std::size_t ok = 0;
  for (const auto& m : rec.results()["motors"]) {
    if (m["status"] == "ok") {
      ++ok;
    } else if (!session->quiet()) {
      fmt::print("motor {} ({}): {}: {}\n", m["position"].get<std::string>(), m["serial"].get<std::string>(),
                 m["status"].get<std::string>(), m.value("reason", ""));
    }
  }
  if (store) {
    if (!session->quiet()) {
      fmt::print("calibration store ({}): {} value(s) of {} unit(s)\n", store->backend(), imported->values_stored,
                 imported->keys.size());
      for (const auto& m : rec.results()["moved_since_last"]) {
        fmt::print("moved since last commissioning: {} ({}) {} {:.2f} -> {:.2f} ({:+.1f} %)\n",
                   m["key"].get<std::string>(), m["position"].get<std::string>(), m["quantity"].get<std::string>(),
                   m["previous"].get<double>(), m["value"].get<double>(), 100.0 * m["relative"].get<double>());
      }
    }
  } else if (!session->quiet()) {
    fmt::print("calibration store: not written (no --db URL)\n");
  }
  out.summary = fmt::format("{}/{} motors commissioned", ok, rec.results()["motors"].size());
  out.exit_code = exit_code_for(rec);
  return out;
}

}  // namespace

DemoStepResult commission_demo_step(const DemoOptions& options) {
  // The demo runs on a simulated bench only when it is one; a real bench still asks.
  // It prints nothing of its own (the demo says what each step did) and stores nothing: the demo
  // stores every record of its session at its end, this one among them.
  const bool simulated = config::Bench::load(options.session.bench_path).fully_simulated();
  SessionOptions quiet = options.session;
  quiet.quiet = true;
  const Outcome o = commission(quiet, options.airframe_path, "", simulated);
  return {procedures::commission::kProcedureName, o.record_path, o.summary, o.exit_code};
}

void register_commission(CLI::App& app, Runner& run) {
  auto options = std::make_shared<CommissionCli>();
  auto* sub = app.add_subcommand("commission",
                                 "Step every motor of an airframe over DroneCAN and fit tau_up, tau_down, dead time");
  add_session_options(*sub, options->session);
  sub->add_option("--airframe", options->airframe, "Airframe file (YAML)")->required();
  sub->add_option("--db", options->db_url, "Calibration store URL (sqlite://PATH or postgresql://...)");
  sub->add_flag("--yes", options->yes, "Confirm that the motors may spin (otherwise asked on the terminal)");
  sub->callback([options, &run] {
    run = [options] {
      const Outcome o = commission(options->session, options->airframe, options->db_url, options->yes);
      return o.exit_code;
    };
  });
}

}  // namespace timerig::cli
