#include "procedures/clock_sync/clock_sync.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/stats/latency_histogram.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sim/sim_rig.hpp"
#include "rig/sync/error_bound.hpp"
#include "rig/sync/make_estimator.hpp"

namespace timerig::procedures {

namespace {

constexpr const char* kProcedure = "clock_sync";
constexpr const char* kVersion = "2";
constexpr const char* kUncertaintyNote =
    "uncertainty_us is one sigma of the offset's scatter about what a symmetric path gives: it excludes the "
    "link asymmetry, which no ping-pong exchange can see; error_bound_us holds whatever the asymmetry";

double quantile(std::vector<double> values, double q) {
  if (values.empty()) {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (values[hi] - values[lo]) * (pos - static_cast<double>(lo));
}

SyncSummary summarise(const std::vector<SyncSecond>& seconds, const std::vector<double>& reset_times,
                      const std::vector<std::pair<double, bool>>& convergence_changes, double band_sigmas,
                      double start_s) {
  SyncSummary s;
  s.seconds = seconds.size();
  std::vector<double> errors;
  for (const auto& [t, converged] : convergence_changes) {
    if (converged) {
      s.convergence_time_s = t - start_s;
      break;
    }
  }
  for (const auto& sec : seconds) {
    if (sec.converged && sec.truth_offset_us) {
      const double e = std::abs(sec.offset_us - *sec.truth_offset_us);
      errors.push_back(e);
      ++s.band_checked;
      if (e > band_sigmas * sec.uncertainty_us) {
        ++s.band_violations;
      }
      if (!sec.error_bound_us || e > *sec.error_bound_us) {
        ++s.bound_violations;
      }
    }
  }
  for (const double at : reset_times) {
    std::optional<double> back;
    for (const auto& [t, converged] : convergence_changes) {
      if (converged && t >= at) {
        back = t - at;
        break;
      }
    }
    s.reconvergence_s.push_back(back);
  }
  if (!errors.empty()) {
    s.p99_error_us = quantile(errors, 0.99);
    s.max_error_us = *std::max_element(errors.begin(), errors.end());
  }
  if (!seconds.empty()) {
    s.final = seconds.back();
  }
  return s;
}

nlohmann::json plots(const std::vector<SyncSecond>& seconds) {
  // Offsets are seconds large and change by milliseconds; the plots show them relative to the first
  // estimate so that microseconds stay visible.
  nlohmann::json t = nlohmann::json::array(), est = nlohmann::json::array(), truth = nlohmann::json::array();
  nlohmann::json lo = nlohmann::json::array(), hi = nlohmann::json::array();
  nlohmann::json et = nlohmann::json::array(), err = nlohmann::json::array(), elo = nlohmann::json::array(),
                 ehi = nlohmann::json::array();
  std::optional<double> base;
  bool have_truth = false;
  for (const auto& s : seconds) {
    if (s.empty) {
      continue;
    }
    if (!base) {
      base = s.offset_us;
    }
    t.push_back(s.t_host_s);
    est.push_back(s.offset_us - *base);
    lo.push_back(s.offset_us - *base - s.uncertainty_us);
    hi.push_back(s.offset_us - *base + s.uncertainty_us);
    truth.push_back(s.truth_offset_us ? *s.truth_offset_us - *base : s.offset_us - *base);
    have_truth = have_truth || s.truth_offset_us.has_value();
    if (s.truth_offset_us && s.converged) {
      et.push_back(s.t_host_s);
      err.push_back(s.offset_us - *s.truth_offset_us);
      elo.push_back(-s.uncertainty_us);
      ehi.push_back(s.uncertainty_us);
    }
  }
  nlohmann::json offset_plot = {
      {"id", "clock_sync_offset"},
      {"title", "Rig offset estimate (relative to the first estimate)"},
      {"kind", "line"},
      {"x_label", "host time (s)"},
      {"y_label", "offset rig - host (us)"},
      {"series",
       {{{"label", "estimate +/- 1 sigma"}, {"x", t}, {"y", est}, {"lower", lo}, {"upper", hi}, {"style", "band"}}}}};
  if (have_truth) {
    offset_plot["series"].push_back({{"label", "truth (simulator)"}, {"x", t}, {"y", truth}, {"style", "line"}});
  }
  nlohmann::json out = nlohmann::json::array({offset_plot});
  if (have_truth) {
    out.push_back({{"id", "clock_sync_error"},
                   {"title", "Estimate - truth after convergence, with the published 1-sigma band"},
                   {"kind", "line"},
                   {"x_label", "host time (s)"},
                   {"y_label", "error (us)"},
                   {"series",
                    {{{"label", "1-sigma band"},
                      {"x", et},
                      {"y", nlohmann::json::array()},
                      {"lower", elo},
                      {"upper", ehi},
                      {"style", "band"}},
                     {{"label", "estimate - truth"}, {"x", et}, {"y", err}, {"style", "points"}}}}});
    // A band series draws lower/upper; its y mirrors the centre for viewers that need one.
    auto& band = out.back()["series"][0];
    for (std::size_t i = 0; i < et.size(); ++i) {
      band["y"].push_back(0.0);
    }
  }
  return out;
}

}  // namespace

nlohmann::json sync_second_json(const SyncSecond& s) {
  nlohmann::json j = {{"t_host_s", s.t_host_s},
                      {"offset_us", s.offset_us},
                      {"drift_ppm", s.drift_ppm},
                      {"drift_sigma_ppm", s.drift_sigma_ppm},
                      {"uncertainty_us", s.uncertainty_us},
                      {"converged", s.converged},
                      {"samples_used", s.samples_used}};
  j["error_bound_us"] = s.error_bound_us ? nlohmann::json(*s.error_bound_us) : nlohmann::json(nullptr);
  j["rtt_us"] = s.rtt_us ? nlohmann::json(*s.rtt_us) : nlohmann::json(nullptr);
  if (s.truth_offset_us) {
    j["truth_offset_us"] = *s.truth_offset_us;
  }
  if (s.truth_drift_ppm) {
    j["truth_drift_ppm"] = *s.truth_drift_ppm;
  }
  return j;
}

SyncRun run_clock_sync(Session& session, const SyncOptions& options) {
  if (options.rate_hz <= 0 || options.rate_hz > 1000) {
    throw BadInput(fmt::format("--rate: got {}, expected a rate in (0, 1000] Hz", options.rate_hz));
  }
  if (options.duration <= Duration{0}) {
    throw BadInput("--duration: expected a positive duration");
  }
  auto estimator = rig::make_clock_sync_estimator(options.estimator);
  record::Record rec(kProcedure, kVersion, session.provenance());
  Runtime& runtime = session.runtime();
  const auto clock_s = [&session] { return session.elapsed_s(); };
  const std::string started = runtime.wall_clock().utc_iso();
  std::vector<SyncSecond> seconds;
  std::unique_ptr<rig::host::RigDevice> rig;
  std::vector<double> reset_times;
  std::optional<double> last_rtt_us;
  std::size_t exchanges = 0;
  // Convergence is tracked per exchange, not per published second, so its time is not rounded up.
  std::vector<std::pair<double, bool>> convergence_changes;
  bool was_converged = false;
  rig::SyncErrorBound error_bound;

  const bool connected = rec.phase("connect", clock_s, [&] {
    rig = rig::host::open_rig(session.bench(), runtime, std::move(estimator));
    const auto& id = rig->client().identity();
    rec.provenance().rig_serial = id.serial;
    rec.provenance().rig_firmware = id.firmware;
    rec.provenance().rig_link = rig->link().provenance();
    rec.subject() = record::Subject{"rig", "timerig-rig", id.serial};
    error_bound.set_timer_hz(id.timer_hz);
    rig->sync().observe([&](const rig::SyncExchange& x, bool accepted) {
      ++exchanges;
      error_bound.add(x);
      last_rtt_us = to_microseconds(x.rtt());
      const bool converged = rig->sync().estimate(x.t4).converged;
      if (converged != was_converged) {
        convergence_changes.emplace_back(x.t4.seconds(), converged);
        was_converged = converged;
      }
      if (options.on_exchange) {
        const auto& client = rig->client();
        options.on_exchange(
            ExchangeRow{x.t1.ns(), client.rig_to_ticks(x.t2), client.rig_to_ticks(x.t3), x.t4.ns(), accepted});
      }
    });
    rig->client().on_reset([&](const rig::host::RigIdentity&) {
      error_bound.clear();
      reset_times.push_back(runtime.now().seconds());
      if (was_converged) {
        convergence_changes.emplace_back(runtime.now().seconds(), false);
        was_converged = false;
      }
    });
  });

  const double start_s = runtime.now().seconds();
  if (connected) {
    rec.phase("synchronise", clock_s, [&] {
      rig->sync().set_acquisition_rate(options.acquisition_rate_hz);
      rig->sync().start(options.rate_hz, options.burst);
      const HostTime start = runtime.now();
      auto* sim_rig = rig->mock_sim_rig();
      // Whole seconds, tolerant of a duration parsed a hair above its nominal value.
      const auto total = static_cast<std::int64_t>(std::ceil(to_seconds(options.duration) - 1e-6));
      for (std::int64_t k = 1; k <= total && !runtime.stop_requested(); ++k) {
        runtime.wait_until(start + timerig::seconds(k));
        rig->ensure_connected();
        const HostTime now = runtime.now();
        const rig::SyncEstimate e = rig->sync().estimate(now);
        SyncSecond s;
        s.t_host_s = now.seconds();
        s.empty = e.empty;
        s.offset_us = e.empty ? 0.0 : to_microseconds(e.model.offset_at(now));
        s.drift_ppm = e.model.rate_ppm();
        s.drift_sigma_ppm = e.model.rate_sigma() * 1e6;
        s.uncertainty_us = to_microseconds(e.uncertainty);
        if (const auto bound = error_bound.at(e, now)) {
          s.error_bound_us = to_microseconds(*bound);
        }
        s.converged = e.converged;
        s.samples_used = e.samples_used;
        s.rtt_us = last_rtt_us;
        last_rtt_us.reset();
        // While the simulated rig is off (before boot, during a reset) it has no clock to be true to.
        if (sim_rig != nullptr && sim_rig->mock_running()) {
          s.truth_offset_us = sim_rig->mock_truth_offset_ns(now) / 1000.0;
          s.truth_drift_ppm = sim_rig->mock_truth_rate_ppm(now);
        }
        seconds.push_back(s);
        if (options.on_second) {
          options.on_second(s);
        }
      }
      rig->sync().stop();
    });
  }

  SyncSummary summary = summarise(seconds, reset_times, convergence_changes, options.band_sigmas, start_s);
  summary.exchanges = exchanges;
  if (rig) {
    summary.accepted = rig->sync().accepted();
    summary.rejected = rig->sync().rejected();
    summary.resets = rig->sync().resets();
  }
  const SyncSecond& last = summary.final;
  const bool simulated = rig && rig->mock_sim_rig() != nullptr;

  if (!seconds.empty()) {
    rec.note(kUncertaintyNote);
    rec.measure({.name = "offset_us",
                 .value = last.offset_us,
                 .unit = "us",
                 .uncertainty = last.uncertainty_us,
                 .description = "rig time - canonical host time at the end of the run"});
    rec.measure({.name = "drift_ppm",
                 .value = last.drift_ppm,
                 .unit = "ppm",
                 .uncertainty = last.drift_sigma_ppm,
                 .description = "rig oscillator frequency error against the host clock"});
    rec.measure({.name = "uncertainty_us",
                 .value = last.uncertainty_us,
                 .unit = "us",
                 .description = "one-sigma uncertainty of the final offset, excluding the link asymmetry"});
    if (last.error_bound_us) {
      rec.measure({.name = "error_bound_us",
                   .value = *last.error_bound_us,
                   .unit = "us",
                   .description = "bound on |offset - truth| at the end of the run, whatever the link asymmetry"});
    }
    // A run that never converged has no convergence time to judge: it fails on its own account.
    rec.measure({.name = "converged",
                 .value = summary.convergence_time_s ? 1.0 : 0.0,
                 .unit = "bool",
                 .limits = record::Limits{1.0, std::nullopt},
                 .description = "the estimate was published as converged during the run"});
    if (summary.convergence_time_s) {
      rec.measure({.name = "convergence_time_s",
                   .value = *summary.convergence_time_s,
                   .unit = "s",
                   .limits = record::Limits{std::nullopt, 30.0},
                   .description = "time from the first exchange until the estimate was published as converged"});
    }
    if (simulated && summary.p99_error_us) {
      rec.measure({.name = "p99_error_us",
                   .value = *summary.p99_error_us,
                   .unit = "us",
                   .limits = record::Limits{std::nullopt, 50.0},
                   .description = "p99 of |offset - truth| over converged seconds (simulated rig)"});
      rec.measure(
          {.name = "band_violations",
           .value = static_cast<double>(summary.band_violations),
           .unit = "count",
           .limits = record::Limits{std::nullopt, 0.0},
           .description = fmt::format("converged seconds with |offset - truth| > {} sigma", options.band_sigmas)});
      rec.measure({.name = "bound_violations",
                   .value = static_cast<double>(summary.bound_violations),
                   .unit = "count",
                   .limits = record::Limits{std::nullopt, 0.0},
                   .description = "converged seconds with |offset - truth| > error_bound_us"});
    }
  }

  auto& r = rec.results();
  r["estimator"] = options.estimator;
  r["rate_hz"] = options.rate_hz;
  r["burst"] = options.burst;
  r["duration_s"] = to_seconds(options.duration);
  r["offset_us"] = last.offset_us;
  r["drift_ppm"] = last.drift_ppm;
  r["drift_sigma_ppm"] = last.drift_sigma_ppm;
  r["uncertainty_us"] = last.uncertainty_us;
  r["uncertainty_excludes_asymmetry"] = true;
  r["uncertainty_note"] = kUncertaintyNote;
  r["error_bound_us"] = last.error_bound_us ? nlohmann::json(*last.error_bound_us) : nullptr;
  // Whether the estimate converged during the run (a run that never did fails); the last second's
  // own flag is `final_converged`.
  r["converged"] = summary.convergence_time_s.has_value();
  r["final_converged"] = last.converged;
  r["convergence_time_s"] = summary.convergence_time_s ? nlohmann::json(*summary.convergence_time_s) : nullptr;
  r["exchanges"] = summary.exchanges;
  r["accepted"] = summary.accepted;
  r["rejected"] = summary.rejected;
  r["resets"] = summary.resets;
  nlohmann::json reconv = nlohmann::json::array();
  for (const auto& v : summary.reconvergence_s) {
    reconv.push_back(v ? nlohmann::json(*v) : nlohmann::json(nullptr));
  }
  r["reconvergence_s"] = reconv;
  r["simulated"] = simulated;
  if (simulated) {
    r["p99_error_us"] = summary.p99_error_us ? nlohmann::json(*summary.p99_error_us) : nullptr;
    r["max_error_us"] = summary.max_error_us ? nlohmann::json(*summary.max_error_us) : nullptr;
    r["band_sigmas"] = options.band_sigmas;
    r["band_checked"] = summary.band_checked;
    r["band_violations"] = summary.band_violations;
    r["bound_violations"] = summary.bound_violations;
  }
  r["calibration"] = nlohmann::json::array();
  // The rig unit's oscillator against the host clock, from the last converged estimate: what the DB
  // keeps per rig unit. A run that never converged calibrates nothing.
  const auto last_converged =
      std::find_if(seconds.rbegin(), seconds.rend(), [](const SyncSecond& sec) { return sec.converged; });
  if (rig && last_converged != seconds.rend()) {
    r["calibration"].push_back({{"kind", "rig_unit"},
                                {"key", rig->client().identity().serial},
                                {"model", "timerig-rig"},
                                {"quantity", "oscillator_ppm"},
                                {"value", last_converged->drift_ppm},
                                {"unit", "ppm"}});
  }
  nlohmann::json per_second = nlohmann::json::array();
  for (const auto& s : seconds) {
    per_second.push_back(sync_second_json(s));
  }
  rec.raw()["seconds"] = per_second;
  rec.raw()["plots"] = plots(seconds);
  rec.set_times(started, runtime.wall_clock().utc_iso());
  return SyncRun{std::move(rec), summary, std::move(seconds)};
}

}  // namespace timerig::procedures
