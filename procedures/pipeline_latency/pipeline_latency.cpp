#include "procedures/pipeline_latency/pipeline_latency.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "core/progress/progress.hpp"
#include "core/stats/latency_histogram.hpp"
#include "procedures/conditions/conditions.hpp"
#include "procedures/conditions/mock_pipeline.hpp"
#include "procedures/live_adapters/camera_latency_feed.hpp"

namespace timerig::procedures::pipeline_latency {

namespace {
/// The latency histogram (its log-linear buckets re-binned onto 120 bars for the picture).
record::Plot histogram_plot(const stats::LatencyHistogram& h) {
  return record::Plot("pipeline-latency-histogram", "Pipeline latency (t_publish - t_measure)",
                      record::Plot::Kind::histogram, "latency (ms)", "messages")
      .add(record::rebinned_bars("messages", h, 1e6, 120))
      .percentile_markers(h.quantile_ns(0.5) * 1e-6, h.quantile_ns(0.99) * 1e-6, h.quantile_ns(0.999) * 1e-6);
}
}  // namespace

namespace {

void write_results(record::Record& rec, const stats::LatencyHistogram& total, std::uint64_t messages,
                   const PipelineLatencyOptions& options, Duration duration) {
  if (total.empty()) {
    throw DeviceError("the pipeline delivered no messages");
  }
  rec.measure({.name = "latency_p50", .value = total.quantile_ns(0.5) * 1e-6, .unit = "ms"});
  rec.measure({.name = "latency_p99",
               .value = total.quantile_ns(0.99) * 1e-6,
               .unit = "ms",
               .limits = {.high = options.p99_limit_ms, .marginal_fraction = 0.1}});
  rec.measure({.name = "latency_p999", .value = total.quantile_ns(0.999) * 1e-6, .unit = "ms"});
  rec.measure({.name = "messages", .value = static_cast<double>(messages), .unit = "count"});
  rec.results()["latency_ms"] = total.summary_json(1e6);
  rec.results()["duration_s"] = to_seconds(duration);
  rec.add_plot(histogram_plot(total));
  rec.raw()["histogram_ns"] = total.buckets_json();
}

/// On a bench with real devices the pipeline is the bench camera: each frame's host arrival minus
/// its driver stamp, for the duration (real time).
record::Record run_camera_pipeline(Session& session, const PipelineLatencyOptions& options) {
  if (!session.bench().has("camera")) {
    throw BadInput(session.bench().file() +
                   ": pipeline-latency needs a simulated bench (mock pipeline) or a real camera: section");
  }
  record::Record rec("pipeline_latency", "1.0", session.provenance());
  rec.subject() = {"pipeline", session.bench().name(), ""};
  auto& rt = session.runtime();
  const std::string started = rt.wall_clock().utc_iso();
  const auto clock = [&session] { return session.elapsed_s(); };
  procedures::conditions::ConditionsScope scope(session, "pipeline-latency",
                                                {.simulated_load = true, .endurance = true});
  const Duration duration = options.duration.value_or(scope.endurance() ? seconds(3600) : seconds(60));

  stats::LatencyHistogram total;
  std::uint64_t messages = 0;
  std::unique_ptr<procedures::live_adapters::CameraLatencyFeed> camera;
  HostTime start{}, end{};
  rec.phase("configure", clock, [&] {
    camera = std::make_unique<procedures::live_adapters::CameraLatencyFeed>(
        session.camera(), rt, procedures::live_adapters::software_trigger_rate(session.camera_settings()),
        [&](const procedures::live_adapters::FrameLatency& f) {
          total.add(f.latency);
          if (f.arrival < end) {
            scope.observe(f.arrival, f.latency);
          }
          ++messages;
        });
    rec.subject() = {"pipeline", session.bench().name(), camera->model()};
  });
  if (!camera) {
    session.finish(rec, started);
    return rec;
  }
  start = rt.now();
  end = start + duration;
  rec.phase("run", clock, [&] {
    Progress progress("pipeline-latency", to_seconds(duration), session.interactive(), session.quiet());
    for (HostTime t = start; t < end && !rt.stop_requested();) {
      t = std::min(t + seconds(1), end);
      rt.wait_until(t);
      progress.update(to_seconds(t - start), fmt::format("{} frames", messages));
    }
    camera->stop();
    progress.finish(fmt::format("{} frames", messages));
  });
  rec.phase("analyze", clock, [&] {
    write_results(rec, total, messages, options, duration);
    const auto counters = camera->counters();
    rec.results()["rate_hz"] = static_cast<double>(messages) / to_seconds(duration);
    rec.results()["traffic_messages"] = 0;
    rec.results()["stages"] = nlohmann::json::array(
        {{{"name", "camera"}, {"distribution", "measured: host arrival - driver stamp of " + camera->name()}}});
    rec.results()["source"] = "camera";
    rec.results()["camera"] = {{"name", camera->name()},          {"model", camera->model()},
                               {"frames", camera->frames()},      {"unstamped", camera->unstamped()},
                               {"delivered", counters.delivered}, {"incomplete", counters.incomplete},
                               {"failed", counters.failed},       {"dropped", counters.dropped}};
    if (camera->software_trigger_hz()) {
      rec.results()["camera"]["software_trigger_hz"] = *camera->software_trigger_hz();
    }
    scope.finish(rec, end);
  });
  session.finish(rec, started);
  return rec;
}

}  // namespace

record::Record run(Session& session, const PipelineLatencyOptions& options) {
  if (session.world() == nullptr) {
    return run_camera_pipeline(session, options);
  }
  record::Record rec("pipeline_latency", "1.0", session.provenance());
  rec.subject() = {"pipeline", session.bench().name(), ""};
  auto& rt = session.runtime();
  const std::string started = rt.wall_clock().utc_iso();
  const auto clock = [&session] { return session.elapsed_s(); };

  procedures::conditions::PipelineConfig config;
  rec.phase("configure", clock, [&] { config = procedures::conditions::pipeline_from_bench(session.bench()); });
  procedures::conditions::ConditionsScope scope(session, "pipeline-latency",
                                                {.simulated_load = true, .endurance = true});
  const Duration duration = options.duration.value_or(scope.endurance() ? seconds(3600) : seconds(60));

  stats::LatencyHistogram total;
  std::uint64_t messages = 0;
  const HostTime start = rt.now();
  const HostTime end = start + duration;
  procedures::conditions::MockLatencyPipeline pipeline(*session.world(), config, scope.mock_traffic(),
                                                       [&](const procedures::conditions::Delivery& d) {
                                                         const Duration latency = d.published - d.measured;
                                                         total.add(latency);
                                                         // Stragglers published after the run still count in the
                                                         // total, but would make a short, biased last window.
                                                         if (d.published < end) {
                                                           scope.observe(d.published, latency);
                                                         }
                                                         ++messages;
                                                       });
  rec.phase("run", clock, [&] {
    Progress progress("pipeline-latency", to_seconds(duration), session.interactive(), session.quiet());
    pipeline.run_until(sim::to_sim(start + duration));
    // Step in one-second slices so progress shows and a stop request is honoured.
    for (HostTime t = start; t < start + duration && !rt.stop_requested();) {
      t = std::min(t + seconds(1), start + duration);
      rt.wait_until(t);
      progress.update(to_seconds(t - start), fmt::format("{} messages", messages));
    }
    // Let messages still in flight arrive (they were measured inside the run).
    rt.wait_for(seconds(2));
    progress.finish(fmt::format("{} messages", messages));
  });
  rec.phase("analyze", clock, [&] {
    write_results(rec, total, messages, options, duration);
    rec.results()["rate_hz"] = config.rate_hz;
    rec.results()["traffic_messages"] = pipeline.traffic_messages();
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& s : config.stages) {
      stages.push_back({{"name", s.name}, {"distribution", s.latency->describe()}});
    }
    rec.results()["stages"] = stages;
    scope.finish(rec, end,
                 {{"traffic_messages", pipeline.traffic_messages()},
                  {"traffic_hz", static_cast<double>(pipeline.traffic_messages()) / to_seconds(duration)}});
  });
  session.finish(rec, started);
  return rec;
}

}  // namespace timerig::procedures::pipeline_latency
