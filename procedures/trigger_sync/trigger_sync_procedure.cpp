#include "procedures/trigger_sync/trigger_sync_procedure.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/stats/latency_histogram.hpp"
#include "procedures/trigger_sync/aravis_acquisition.hpp"
#include "procedures/trigger_sync/camera_clock_fit.hpp"
#include "procedures/trigger_sync/sim_triggered_camera.hpp"
#include "procedures/trigger_sync/trigger_line.hpp"

namespace timerig::trigger_sync {

namespace {

using nlohmann::json;

/// The camera's trigger line is a rig output: the bench's rig (through its own host driver and
/// clock sync) fires each trigger at a canonical time and reports where its timer put the edge;
/// the mock camera on that wire latches it in its own clock.
void acquire_simulated(Session& session, const TriggerSyncOptions& options, Acquisition& a) {
  auto& world = *session.world();
  const auto& bench = session.bench();
  const auto params = SimCameraParams::parse(bench.device("camera"));
  a.camera_model = params.model;
  a.backend = "mock";
  TriggerLine line(bench, session.runtime());
  line.name_rig_in(a);
  const auto channel = static_cast<int>(bench.device("trigger").node.integer("channel"));
  SimTriggeredCamera camera(world, params, channel);
  line.fire(options, a.triggers, [&] {
    for (auto& f : camera.take_frames()) {
      a.frames.push_back(f);
    }
  });
}

/// The record every run starts from, whatever happens to its devices later.
record::Record new_record(Session& session) { return {"trigger-sync", "1.0", session.provenance()}; }

json summary_us(const std::vector<double>& values_ns) {
  stats::LatencyHistogram h;
  for (const double v : values_ns) {
    h.add_ns(std::llround(v));
  }
  return h.summary_json(1e3);
}

/// `acquired`: whether the acquisition ran to its end (a lost device ends it early).
void analyse_into(record::Record& rec, Session& session, const Acquisition& a, const TriggerSyncOptions& options,
                  const std::string& started_utc, bool acquired) {
  rec.subject() = {"camera_model", a.camera_model, ""};
  if (!a.rig_serial.empty()) {
    rec.provenance().rig_serial = a.rig_serial;
    rec.provenance().rig_firmware = a.rig_firmware;
    rec.provenance().rig_link = a.rig_link;
  }
  auto clock_s = [&session] { return session.elapsed_s(); };
  MatchResult m;
  std::optional<CameraClockFit> fit;
  std::vector<double> delays_ns;
  std::vector<std::size_t> fitted;  // trigger index of each fitted pair
  rec.phase("match", clock_s, [&] { m = match_frames(a.triggers, a.frames, options.match); });
  const bool has_latch = !a.frames.empty() && a.frames.front().trigger_latch.has_value();
  rec.phase("fit", clock_s, [&] {
    std::vector<StampPair> pairs;
    for (const auto& mm : m.matches) {
      const auto& f = a.frames[mm.frame];
      const auto& t = a.triggers[mm.trigger];
      if (!t.reported) {
        continue;
      }
      // With a latch, the pair is one instant (the trigger edge) in two clocks. Without it, the
      // exposure start is used, and the trigger delay is folded into the fitted offset.
      pairs.push_back({t.fired, has_latch ? *f.trigger_latch : f.exposure_start, t.uncertainty});
      fitted.push_back(mm.trigger);
    }
    if (pairs.size() < 3 && !acquired) {
      return;  // the acquisition ended early, before three triggers were matched: nothing to fit
    }
    fit = fit_camera_clock(pairs);
    if (has_latch) {
      for (const auto& mm : m.matches) {
        const auto& f = a.frames[mm.frame];
        // Camera-clock interval to canonical duration through the fitted rate.
        delays_ns.push_back(static_cast<double>((f.exposure_start - *f.trigger_latch).count()) /
                            (1.0 + fit->drift_ppm * 1e-6));
      }
    }
  });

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
  json plots = json::array();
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
    json x = json::array();
    json y = json::array();
    for (std::size_t i = 0; i < fit->residuals_ns.size(); ++i) {
      x.push_back(to_seconds(a.triggers[fitted[i]].fired - fit->reference));
      y.push_back(fit->residuals_ns[i] * 1e-3);
    }
    plots.push_back({{"id", "clock_fit_residuals"},
                     {"title", "Camera clock fit residuals"},
                     {"kind", "scatter"},
                     {"x_label", "time from reference (s)"},
                     {"y_label", "residual (us)"},
                     {"series", json::array({{{"label", a.camera_model}, {"x", x}, {"y", y}, {"style", "points"}}})}});
  }
  if (!delays_ns.empty()) {
    double mean = 0;
    for (const double d : delays_ns) {
      mean += d / static_cast<double>(delays_ns.size());
    }
    double ss = 0;
    for (const double d : delays_ns) {
      ss += (d - mean) * (d - mean);
    }
    const double sd = std::sqrt(ss / std::max<double>(1.0, static_cast<double>(delays_ns.size()) - 1.0));
    r["trigger_delay_us"] = summary_us(delays_ns);
    r["trigger_delay_mean_us"] = mean * 1e-3;
    r["trigger_jitter_us"] = sd * 1e-3;
    rec.measure({.name = "trigger_delay_us",
                 .value = mean * 1e-3,
                 .unit = "us",
                 .uncertainty = sd * 1e-3 / std::sqrt(static_cast<double>(delays_ns.size())),
                 .description = "trigger edge -> exposure start"});
    rec.measure({.name = "trigger_jitter_us", .value = sd * 1e-3, .unit = "us"});
    r["calibration"].push_back({{"kind", "sensor_model"},
                                {"key", a.camera_model},
                                {"quantity", "trigger_delay_us"},
                                {"value", mean * 1e-3},
                                {"unit", "us"},
                                {"uncertainty", sd * 1e-3}});
    stats::LatencyHistogram h;
    for (const double d : delays_ns) {
      h.add_ns(std::llround(d));
    }
    json hx = json::array();
    json hy = json::array();
    for (const auto& b : h.buckets_json()) {
      hx.push_back(b[0].get<double>() * 1e-3);
      hy.push_back(b[2].get<double>());
    }
    plots.push_back({{"id", "trigger_delay"},
                     {"title", "Trigger -> exposure start"},
                     {"kind", "histogram"},
                     {"x_label", "delay (us)"},
                     {"y_label", "frames"},
                     {"series", json::array({{{"label", a.camera_model}, {"x", hx}, {"y", hy}, {"style", "bars"}}})}});
  } else if (!a.frames.empty() && !has_latch) {
    rec.note("the camera reports no trigger latch: the trigger delay is folded into the clock offset");
  }
  rec.raw()["plots"] = plots;
  rec.set_times(started_utc, session.runtime().wall_clock().utc_iso());
}

}  // namespace

record::Record analyse_trigger_sync(Session& session, const Acquisition& a, const TriggerSyncOptions& options,
                                    const std::string& started_utc) {
  auto rec = new_record(session);
  analyse_into(rec, session, a, options, started_utc, /*acquired=*/true);
  return rec;
}

record::Record run_trigger_sync(Session& session, const TriggerSyncOptions& options) {
  if (!(options.rate_hz > 0) || options.triggers < 3) {
    throw BadInput("trigger-sync: needs --rate-hz > 0 and at least 3 triggers");
  }
  const std::string started = session.runtime().wall_clock().utc_iso();
  const auto& camera = session.bench().device("camera");
  auto o = options;
  if (camera.driver == "aravis") {
    o.match.id_modulus = 65536;  // GigE Vision block ids: 16 bits, 0 skipped on wrap
    o.match.id_skips_zero = true;
  } else if (camera.driver != "mock" || session.world() == nullptr) {
    camera.node.fail("driver", "mock (on a simulated bench) or aravis");
  }
  // A device lost mid-run aborts the acquisition; what came before it is still matched and fitted,
  // and the record says it is partial.
  auto rec = new_record(session);
  Acquisition acquisition;
  const bool acquired = rec.phase(
      "acquire", [&session] { return session.elapsed_s(); },
      [&] {
        if (camera.driver == "aravis") {
          acquire_aravis(session.runtime(), session.bench(), o, acquisition);
        } else {
          acquire_simulated(session, o, acquisition);
        }
      });
  analyse_into(rec, session, acquisition, o, started, acquired);
  return rec;
}

}  // namespace timerig::trigger_sync
