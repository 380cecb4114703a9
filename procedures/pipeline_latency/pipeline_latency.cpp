#include "procedures/pipeline_latency/pipeline_latency.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "core/progress/progress.hpp"
#include "core/stats/latency_histogram.hpp"
#include "procedures/conditions/conditions.hpp"

namespace timerig::procedures::pipeline_latency {

namespace {
/// The latency histogram (its log-linear buckets re-binned onto 120 bars for the picture).
record::Plot histogram_plot(const stats::LatencyHistogram& h) {
  return record::Plot("pipeline-latency-histogram", "Pipeline latency (t_publish - t_measure)",
                      record::Plot::Kind::histogram, "latency (ms)", "messages")
      .add(record::rebinned_bars("messages", h, 1e6, 120))
      .percentile_markers(h.quantile_ns(0.5) * 1e-6, h.quantile_ns(0.99) * 1e-6, h.quantile_ns(0.999) * 1e-6);
}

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

}  // namespace

record::Record run(Session& session, const PipelineLatencyOptions& options) {
  record::Record rec("pipeline_latency", "1.0", session.provenance());
  rec.subject() = {"pipeline", session.bench().name(), ""};
  auto& rt = session.runtime();
  const std::string started = rt.wall_clock().utc_iso();
  const auto clock = [&session] { return session.elapsed_s(); };
  procedures::conditions::ConditionsScope scope(session, "pipeline-latency",
                                                {.simulated_load = true, .endurance = true});
  const Duration duration = options.duration.value_or(scope.endurance() ? seconds(3600) : seconds(60));

  drivers::pipeline::MessagePipeline* pipeline = nullptr;
  rec.phase("configure", clock, [&] {
    pipeline = &session.pipeline();
    rec.subject() = {"pipeline", session.bench().name(), pipeline->camera_model()};
  });
  if (pipeline == nullptr) {
    session.finish(rec, started);
    return rec;
  }
  stats::LatencyHistogram total;
  std::uint64_t messages = 0;
  const HostTime start = rt.now();
  const HostTime end = start + duration;
  rec.phase("run", clock, [&] {
    Progress progress("pipeline-latency", to_seconds(duration), session.interactive(), session.quiet());
    pipeline->start(
        end,
        [&](const drivers::pipeline::Delivery& d) {
          const Duration latency = d.published - d.measured;
          total.add(latency);
          // Stragglers published after the run still count in the total, but would
          // make a short, biased last window.
          if (d.published < end) {
            scope.observe(d.published, latency);
          }
          ++messages;
        },
        scope.mock_traffic());
    // Step in one-second slices so progress shows and a stop request is honoured.
    for (HostTime t = start; t < end && !rt.stop_requested();) {
      t = std::min(t + seconds(1), end);
      rt.wait_until(t);
      progress.update(to_seconds(t - start), fmt::format("{} messages", messages));
    }
    // Let messages still in flight arrive (they were measured inside the run).
    if (!rt.stop_requested()) {
      rt.wait_for(pipeline->in_flight_grace());
    }
    pipeline->stop();
    progress.finish(fmt::format("{} messages", messages));
  });
  rec.phase("analyze", clock, [&] {
    write_results(rec, total, messages, options, duration);
    const auto counters = pipeline->counters();
    // A simulated pipeline measures at its configured rate; a camera's rate is what arrived.
    rec.results()["rate_hz"] =
        pipeline->rate_hz() > 0 ? pipeline->rate_hz() : static_cast<double>(messages) / to_seconds(duration);
    rec.results()["traffic_messages"] = counters.traffic;
    rec.results()["stages"] = pipeline->stages();
    rec.results()["source"] = pipeline->source();
    if (const auto details = pipeline->details(); !details.is_null()) {
      rec.results()[pipeline->source()] = details;
    }
    scope.finish(rec, end,
                 {{"traffic_messages", counters.traffic},
                  {"traffic_hz", static_cast<double>(counters.traffic) / to_seconds(duration)}});
  });
  session.finish(rec, started);
  return rec;
}

}  // namespace timerig::procedures::pipeline_latency
