#include <algorithm>
#include <cmath>

#include "core/stats/latency_histogram.hpp"
#include "procedures/pps/steps.hpp"

namespace timerig::procedures::pps {

using nlohmann::json;

namespace {

json source_json(const SourceAnalysis& s) {
  const auto& r = s.best();
  json adev = json::array();
  for (const auto& p : r.adev) {
    adev.push_back({{"tau_s", p.tau_s}, {"adev", p.adev}, {"terms", p.terms}});
  }
  json j = {{"name", s.name},
            {"clock", s.clock},
            {"pulses", r.pulses.size()},
            {"missed_pulses", r.missed},
            {"spurious_pulses", r.spurious},
            {"lost_edges", s.lost.count ? json(*s.lost.count) : json(nullptr)},
            {"pulses_lost_by_observer", s.pulses_lost},
            {"period_ns", r.period_ns},
            {"period_sigma_ns", r.period_sigma_ns},
            {"frequency_offset_ppm", r.frequency_offset_ppm},
            {"jitter_ns", r.abs_jitter.summary_json(1.0)},
            {"jitter_rms_ns", r.jitter_rms_ns},
            {"quantization_corrected", s.corrected.has_value()},
            {"adev", adev}};
  if (!s.lost.count) {
    j["lost_edges_unknown"] = s.lost.unknown_because;
  }
  if (s.corrected) {
    j["jitter_uncorrected_ns"] = s.raw.abs_jitter.summary_json(1.0);
    j["jitter_rms_uncorrected_ns"] = s.raw.jitter_rms_ns;
  }
  return j;
}

/// The sync estimate's error bound once PPS truth has measured the link asymmetry. Ping-pong's
/// bound allows the whole round trip's split to be unknown; with the asymmetry measured as
/// a +- sigma, an estimate corrected by a/2 is off by at most that bound less |a|/2 (the split's
/// known part), plus three sigmas of a/2. Uncorrected, the bound stays the ping-pong one. Checked
/// against the truth at every edge.
struct SyncErrorBoundWithPps {
  std::optional<double> final_us;
  std::size_t violations = 0;
};

SyncErrorBoundWithPps pps_error_bound(const TruthCheckResult& t, bool applied) {
  SyncErrorBoundWithPps out;
  const double known_ns = applied ? std::abs(t.asymmetry_ns) / 2.0 - 3.0 * t.asymmetry_sigma_ns / 2.0 : 0.0;
  for (std::size_t i = 0; i < t.pairs.size(); ++i) {
    if (!t.pairs[i].error_bound_ns) {
      continue;
    }
    const double bound_ns = *t.pairs[i].error_bound_ns - std::max(0.0, known_ns);
    const double error_ns = applied ? t.corrected_residuals_ns[i] : t.pairs[i].residual_ns();
    out.violations += std::abs(error_ns) > bound_ns ? 1 : 0;
    out.final_us = bound_ns * 1e-3;
  }
  return out;
}

}  // namespace

void write_record(record::Record& rec, const Acquired& a, const std::vector<SourceAnalysis>& sources,
                  const std::optional<TruthCheckResult>& truth, const PpsOptions& options) {
  json& results = rec.results();
  results["duration_s"] = to_seconds(options.duration);
  results["sources"] = json::array();
  std::uint64_t missed = 0;
  std::uint64_t spurious = 0;
  for (const auto& s : sources) {
    const auto& r = s.best();
    results["sources"].push_back(source_json(s));
    missed = std::max(missed, r.missed);
    spurious = std::max(spurious, r.spurious);
    const std::string prefix = s.clock + ".";
    rec.measure({.name = prefix + "period_ns",
                 .value = r.period_ns,
                 .unit = "ns",
                 .uncertainty = r.period_sigma_ns,
                 .description = "PPS period in the " + s.clock + " clock (" + s.name + ")"});
    rec.measure({.name = prefix + "jitter_p99_ns",
                 .value = r.abs_jitter.quantile_ns(0.99),
                 .unit = "ns",
                 .description = "p99 of |residual| about the fitted pulse grid"});
    rec.measure({.name = prefix + "missed_pulses", .value = static_cast<double>(r.missed), .unit = "pulses"});
    rec.measure({.name = prefix + "spurious_pulses", .value = static_cast<double>(r.spurious), .unit = "pulses"});
    rec.add_plot(record::Plot("jitter_" + s.clock, "PPS jitter seen by " + s.name, record::Plot::Kind::histogram,
                              "|residual| (ns)", "pulses")
                     .add(record::bucket_bars("pulses", r.abs_jitter)));
    record::Series adev{.label = s.name, .style = "line"};
    for (const auto& p : r.adev) {
      adev.point(p.tau_s, p.adev);
    }
    rec.add_plot(record::Plot("adev_" + s.clock, "Allan deviation of the " + s.clock + " clock against GPS",
                              record::Plot::Kind::line, "tau (s)", "ADEV")
                     .add(std::move(adev)));
  }
  results["missed_pulses"] = missed;
  results["spurious_pulses"] = spurious;
  results["calibration"] = json::array();

  const auto rig_it = std::find_if(sources.begin(), sources.end(), [](const auto& s) { return s.clock == "rig"; });
  if (rig_it != sources.end()) {
    const auto& r = rig_it->best();
    const double ppm_sigma = r.period_sigma_ns / r.period_ns * 1e6;
    results["oscillator_ppm"] = record::with_uncertainty(r.frequency_offset_ppm, ppm_sigma, "uncertainty_ppm");
    rec.measure({.name = "rig.oscillator_ppm",
                 .value = r.frequency_offset_ppm,
                 .unit = "ppm",
                 .uncertainty = ppm_sigma,
                 .description = "rig oscillator frequency offset against GPS"});
    rec.calibrate({.kind = "rig_unit",
                   .key = a.rig_serial,
                   .quantity = "oscillator_ppm",
                   .value = r.frequency_offset_ppm,
                   .unit = "ppm",
                   .uncertainty = ppm_sigma});
  } else {
    rec.note("no rig input is wired to the PPS (pps.rig_channel): no oscillator or sync truth check");
  }

  if (truth && !truth->pairs.empty()) {
    const auto& t = *truth;
    results["asymmetry_us"] = record::with_uncertainty(t.asymmetry_ns * 1e-3, t.asymmetry_sigma_ns * 1e-3);
    std::vector<double> abs_res;
    std::vector<double> abs_corr;
    record::Series raw_residuals{.label = "estimator - truth", .style = "points"};
    record::Series corrected_residuals{.label = "asymmetry corrected", .style = "points"};
    const auto t0 = t.pairs.front().host;
    for (std::size_t i = 0; i < t.pairs.size(); ++i) {
      abs_res.push_back(std::abs(t.pairs[i].residual_ns()));
      abs_corr.push_back(std::abs(t.corrected_residuals_ns[i]));
      raw_residuals.point(to_seconds(t.pairs[i].host - t0), t.pairs[i].residual_ns() * 1e-3);
      corrected_residuals.point(to_seconds(t.pairs[i].host - t0), t.corrected_residuals_ns[i] * 1e-3);
    }
    const SyncErrorBoundWithPps bound = pps_error_bound(t, options.apply_asymmetry);
    json sync = {{"estimator", options.estimator},
                 {"pairs", t.pairs.size()},
                 {"unpaired_host_edges", t.unpaired_host},
                 {"exchanges", a.exchanges},
                 {"exchanges_rejected", a.exchanges_rejected},
                 {"host_latency_us", to_microseconds(t.host_latency.latency)},
                 {"host_latency_sigma_us", to_microseconds(t.host_latency.sigma)},
                 {"residual_mean_us", t.residual_mean_ns * 1e-3},
                 {"residual_mean_sigma_us", t.residual_mean_sigma_ns * 1e-3},
                 {"residual_sd_us", t.residual_sd_ns * 1e-3},
                 {"residual_correlation_edges", t.residual_correlation_edges},
                 {"effective_samples", t.effective_samples},
                 {"residual_p99_us", stats::sample_quantile(abs_res, 0.99) * 1e-3},
                 {"error_bound_us", bound.final_us ? json(*bound.final_us) : json(nullptr)},
                 {"error_bound_violations", bound.violations},
                 {"asymmetry_applied", options.apply_asymmetry}};
    if (options.apply_asymmetry) {
      sync["applied_asymmetry_us"] = t.asymmetry_ns * 1e-3;
      sync["corrected_residual_p99_us"] = stats::sample_quantile(abs_corr, 0.99) * 1e-3;
    }
    results["sync_truth"] = sync;
    rec.measure({.name = "asymmetry_us",
                 .value = t.asymmetry_ns * 1e-3,
                 .unit = "us",
                 .uncertainty = t.asymmetry_sigma_ns * 1e-3,
                 .description = "link asymmetry (extra host->rig delay) revealed by PPS truth"});
    rec.measure({.name = "sync_residual_p99_us",
                 .value = stats::sample_quantile(options.apply_asymmetry ? abs_corr : abs_res, 0.99) * 1e-3,
                 .unit = "us",
                 .description =
                     options.apply_asymmetry ? "estimator - PPS truth, asymmetry corrected" : "estimator - PPS truth"});
    record::Plot residual_plot("sync_residual", "Ping-pong offset minus PPS truth", record::Plot::Kind::scatter,
                               "time (s)", "residual (us)");
    residual_plot.add(std::move(raw_residuals));
    if (options.apply_asymmetry) {
      residual_plot.add(std::move(corrected_residuals));
    }
    rec.add_plot(residual_plot);
  } else if (a.has_rig) {
    rec.mark_partial("sync truth check: the estimator never converged or no edges could be paired");
  }
}

}  // namespace timerig::procedures::pps
