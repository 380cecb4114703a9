#include <algorithm>
#include <optional>

#include <fmt/format.h>

#include "procedures/clock_sync/steps.hpp"

namespace timerig::procedures::clock_sync {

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

namespace {

constexpr const char* kUncertaintyNote =
    "uncertainty_us is one sigma of the offset's scatter about what a symmetric path gives: it excludes the "
    "link asymmetry, which no ping-pong exchange can see; error_bound_us holds whatever the asymmetry";

/// The offset estimate with its band (and the simulator's truth), and on a simulated rig the error
/// against the truth after convergence with the published band.
std::vector<record::Plot> plots(const std::vector<SyncSecond>& seconds) {
  // Offsets are seconds large and change by milliseconds; the plots show them relative to the first
  // estimate so that microseconds stay visible.
  record::Series estimate{.label = "estimate +/- 1 sigma", .style = "band"};
  record::Series truth{.label = "truth (simulator)", .style = "line"};
  record::Series band{.label = "1-sigma band", .style = "band"};
  record::Series error{.label = "estimate - truth", .style = "points"};
  std::optional<double> base;
  bool have_truth = false;
  for (const auto& s : seconds) {
    if (s.empty) {
      continue;
    }
    if (!base) {
      base = s.offset_us;
    }
    estimate.point(s.t_host_s, s.offset_us - *base);
    estimate.lower.push_back(s.offset_us - *base - s.uncertainty_us);
    estimate.upper.push_back(s.offset_us - *base + s.uncertainty_us);
    truth.point(s.t_host_s, s.truth_offset_us ? *s.truth_offset_us - *base : s.offset_us - *base);
    have_truth = have_truth || s.truth_offset_us.has_value();
    if (s.truth_offset_us && s.converged) {
      error.point(s.t_host_s, s.offset_us - *s.truth_offset_us);
      // A band series draws lower/upper; its y is the centre for viewers that need one.
      band.point(s.t_host_s, 0.0);
      band.lower.push_back(-s.uncertainty_us);
      band.upper.push_back(s.uncertainty_us);
    }
  }
  record::Plot offset("clock_sync_offset", "Rig offset estimate (relative to the first estimate)",
                      record::Plot::Kind::line, "host time (s)", "offset rig - host (us)");
  offset.add(std::move(estimate));
  std::vector<record::Plot> out;
  if (!have_truth) {
    out.push_back(std::move(offset));
    return out;
  }
  offset.add(std::move(truth));
  out.push_back(std::move(offset));
  out.push_back(record::Plot("clock_sync_error", "Estimate - truth after convergence, with the published 1-sigma band",
                             record::Plot::Kind::line, "host time (s)", "error (us)")
                    .add(std::move(band))
                    .add(std::move(error)));
  return out;
}

}  // namespace

void write_record(record::Record& rec, const Acquisition& a, const SyncSummary& summary, const SyncOptions& options) {
  const SyncSecond& last = summary.final;
  const bool simulated = a.simulated;
  const auto& seconds = a.seconds;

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
  if (!a.rig_serial.empty() && last_converged != seconds.rend()) {
    rec.calibrate({.kind = "rig_unit",
                   .key = a.rig_serial,
                   .model = "timerig-rig",
                   .quantity = "oscillator_ppm",
                   .value = last_converged->drift_ppm,
                   .unit = "ppm"});
  }
  nlohmann::json per_second = nlohmann::json::array();
  for (const auto& s : seconds) {
    per_second.push_back(sync_second_json(s));
  }
  rec.raw()["seconds"] = per_second;
  for (const auto& plot : plots(seconds)) {
    rec.add_plot(plot);
  }
}

}  // namespace timerig::procedures::clock_sync
