#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/stats/latency_histogram.hpp"
#include "procedures/trigger_sync/steps.hpp"
#include "procedures/trigger_sync/trigger_delay.hpp"

namespace timerig::procedures::trigger_sync {

using nlohmann::json;

namespace {

json summary_us(const std::vector<double>& values_ns) {
  stats::LatencyHistogram h;
  for (const double v : values_ns) {
    h.add_ns(std::llround(v));
  }
  return h.summary_json(1e3);
}

}  // namespace

void write_record(record::Record& rec, const Acquisition& a, const Analysis& analysis) {
  const auto& m = analysis.matching;
  const auto& fit = analysis.fit;
  const auto& delays_ns = analysis.delays_ns;
  const auto& fitted = analysis.fitted;
  const bool has_latch = analysis.has_latch;
  json& r = rec.results();
  r["backend"] = a.backend;
  r["triggers"] = a.triggers.size();
  r["frames"] = a.frames.size();
  r["matched"] = m.matches.size();
  r["dropped_frames"] = m.triggers_without_frame;
  r["unmatched_frames"] = m.frames_without_trigger;
  r["resyncs"] = m.resyncs;
  r["trigger_reports_lost"] =
      std::count_if(a.triggers.begin(), a.triggers.end(), [](const TriggerFired& t) { return !t.reported; });
  r["calibration"] = json::array();
  rec.measure({.name = "unmatched_frames",
               .value = static_cast<double>(m.frames_without_trigger),
               .unit = "frames",
               .limits = {.high = 0.0},
               .description = "frames no trigger could account for"});
  if (a.untriggered_frames) {
    r["untriggered_frames"] = *a.untriggered_frames;
    rec.measure(
        {.name = "untriggered_frames",
         .value = static_cast<double>(*a.untriggered_frames),
         .unit = "frames",
         .limits = {.high = 0.0},
         .description = "frames delivered before any trigger (a camera free-running despite its trigger mode)"});
    if (*a.untriggered_frames > 0) {
      rec.note(
          fmt::format("the camera delivered {} frame(s) before the first trigger: it is not obeying its "
                      "trigger mode, so frames cannot be attributed to triggers",
                      *a.untriggered_frames));
    }
  }
  if (fit) {
    // The fit's own sigma treats each trigger's error as independent; the rig's sync error is not
    // (it wanders slowly, shared by neighbouring triggers), so the offset is no better than it.
    std::vector<double> sync_sigmas_ns;
    for (const auto& mm : m.matches) {
      sync_sigmas_ns.push_back(static_cast<double>(a.triggers[mm.trigger].uncertainty.count()));
    }
    const double sync_sigma_ns = sync_sigmas_ns.empty() ? 0.0 : stats::sample_quantile(sync_sigmas_ns, 0.5);
    const double offset_sigma_ns = std::hypot(fit->offset_sigma_ns, sync_sigma_ns);
    // Likewise the drift: the sync error at the two ends of the run may differ by ~sqrt(2) sigma.
    const double span_s =
        fitted.size() < 2 ? 0.0 : to_seconds(a.triggers[fitted.back()].fired - a.triggers[fitted.front()].fired);
    const double drift_sigma_ppm =
        span_s > 0 ? std::hypot(fit->drift_sigma_ppm, std::sqrt(2.0) * sync_sigma_ns * 1e-9 / span_s * 1e6)
                   : fit->drift_sigma_ppm;
    r["camera_clock"] = {{"offset_us", record::with_uncertainty(fit->offset_ns * 1e-3, offset_sigma_ns * 1e-3)},
                         {"fit_offset_sigma_us", fit->offset_sigma_ns * 1e-3},
                         {"sync_uncertainty_us", sync_sigma_ns * 1e-3},
                         {"drift_ppm", record::with_uncertainty(fit->drift_ppm, drift_sigma_ppm, "uncertainty_ppm")},
                         {"fit_drift_sigma_ppm", fit->drift_sigma_ppm},
                         {"reference_host_s", fit->reference.seconds()},
                         {"residual_rms_us", fit->residual_rms_ns * 1e-3},
                         {"outliers", fit->outliers},
                         {"stamp", has_latch ? "trigger_latch" : "exposure_start"}};
    rec.measure({.name = "camera_clock_offset_us",
                 .value = fit->offset_ns * 1e-3,
                 .unit = "us",
                 .uncertainty = offset_sigma_ns * 1e-3,
                 .description = "camera clock - canonical at the reference time"});
    rec.measure(
        {.name = "camera_clock_drift_ppm", .value = fit->drift_ppm, .unit = "ppm", .uncertainty = drift_sigma_ppm});
    rec.measure({.name = "clock_fit_residual_rms_us", .value = fit->residual_rms_ns * 1e-3, .unit = "us"});
    record::Series residuals{.label = a.camera_model, .style = "points"};
    for (std::size_t i = 0; i < fit->residuals_ns.size(); ++i) {
      residuals.point(to_seconds(a.triggers[fitted[i]].fired - fit->reference), fit->residuals_ns[i] * 1e-3);
    }
    rec.add_plot(record::Plot("clock_fit_residuals", "Camera clock fit residuals", record::Plot::Kind::scatter,
                              "time from reference (s)", "residual (us)")
                     .add(std::move(residuals)));
  }
  if (!delays_ns.empty()) {
    const TriggerDelay delay = estimate_trigger_delay(delays_ns);
    r["trigger_delay_us"] = summary_us(delays_ns);
    r["trigger_delay_mean_us"] = delay.mean_ns * 1e-3;
    r["trigger_delay_estimate_us"] = record::with_uncertainty(delay.mean_ns * 1e-3, delay.mean_sigma_ns * 1e-3);
    r["trigger_jitter_us"] = delay.jitter_ns * 1e-3;
    rec.measure({.name = "trigger_delay_us",
                 .value = delay.mean_ns * 1e-3,
                 .unit = "us",
                 .uncertainty = delay.mean_sigma_ns * 1e-3,
                 .description = "trigger edge -> exposure start"});
    rec.measure({.name = "trigger_jitter_us",
                 .value = delay.jitter_ns * 1e-3,
                 .unit = "us",
                 .uncertainty = delay.jitter_sigma_ns * 1e-3,
                 .description = "spread of single frames' delay about it"});
    // The delay's uncertainty is its estimate's; the jitter is its own quantity.
    rec.calibrate({.kind = "sensor_model",
                   .key = a.camera_model,
                   .quantity = "trigger_delay_us",
                   .value = delay.mean_ns * 1e-3,
                   .unit = "us",
                   .uncertainty = delay.mean_sigma_ns * 1e-3});
    rec.calibrate({.kind = "sensor_model",
                   .key = a.camera_model,
                   .quantity = "trigger_jitter_us",
                   .value = delay.jitter_ns * 1e-3,
                   .unit = "us",
                   .uncertainty = delay.jitter_sigma_ns * 1e-3});
    stats::LatencyHistogram h;
    for (const double d : delays_ns) {
      h.add_ns(std::llround(d));
    }
    rec.add_plot(record::Plot("trigger_delay", "Trigger -> exposure start", record::Plot::Kind::histogram, "delay (us)",
                              "frames")
                     .add(record::bucket_bars(a.camera_model, h, 1e3)));
  } else if (!a.frames.empty() && !has_latch) {
    rec.note("the camera reports no trigger latch: the trigger delay is folded into the clock offset");
  }
}

}  // namespace timerig::procedures::trigger_sync
