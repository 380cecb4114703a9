#include "procedures/conditions/mock_pipeline.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace timerig::procedures::conditions {

namespace {
PipelineStage parse_stage(const config::ConfigNode& node, bool allow_leak) {
  std::vector<std::string> extra = {"name"};
  if (allow_leak) {
    extra.emplace_back("leak_us_per_min");
  }
  PipelineStage s;
  s.name = node.string("name");
  s.latency = stats::parse_distribution(node, extra);
  if (allow_leak) {
    s.leak_us_per_min = node.number_or("leak_us_per_min", 0.0, config::Range::non_negative());
  }
  return s;
}
}  // namespace

PipelineConfig parse_pipeline(const config::ConfigNode& node) {
  node.expect_map("a pipeline {rate_hz, stages, link_service}");
  node.expect_keys({"rate_hz", "stages", "link_service", "stalls"});
  PipelineConfig c;
  c.rate_hz = node.number_or("rate_hz", c.rate_hz, {0.0, 100000.0, true, false});
  const auto stages = node.child("stages");
  if (!stages.is_sequence() || stages.items().empty()) {
    stages.fail_here("a list of stages {name, <distribution>, leak_us_per_min}");
  }
  for (const auto& s : stages.items()) {
    c.stages.push_back(parse_stage(s, true));
  }
  if (const auto stalls = node.optional_child("stalls")) {
    for (const auto& st : stalls->items()) {
      st.expect_map("a stall {at_s, for_s}");
      st.expect_keys({"at_s", "for_s"});
      c.stalls.push_back({from_seconds(st.number("at_s", config::Range::non_negative())),
                          from_seconds(st.number("for_s", config::Range::positive()))});
    }
  }
  if (const auto link = node.optional_child("link_service")) {
    c.link_service = stats::parse_distribution(*link);
  }
  return c;
}

PipelineConfig pipeline_from_bench(const config::Bench& bench) {
  if (const auto procs = bench.root().optional_child("procedures")) {
    if (const auto p = procs->optional_child("pipeline_latency")) {
      return parse_pipeline(*p);
    }
  }
  if (bench.has("camera")) {
    if (const auto mock = bench.device("camera").mock()) {
      if (const auto stages = mock->optional_child("pipeline")) {
        PipelineConfig c;
        c.rate_hz = mock->number_or("fps", 30.0, config::Range::positive());
        c.drop_prob = mock->number_or("drop_prob", 0.0, config::Range::probability());
        for (const auto& s : stages->items()) {
          c.stages.push_back(parse_stage(s, false));
        }
        return c;
      }
    }
  }
  throw BadInput(bench.file() +
                 ": no latency pipeline: add procedures.pipeline_latency {rate_hz, stages} or camera.mock.pipeline");
}

MockLatencyPipeline::MockLatencyPipeline(sim::SimWorld& world, PipelineConfig config,
                                         std::optional<MockTraffic> traffic, Sink sink)
    : world_(world),
      config_(std::move(config)),
      traffic_(std::move(traffic)),
      sink_(std::move(sink)),
      rng_(world.rng("mock-pipeline")),
      traffic_rng_(world.rng("mock-pipeline-traffic")),
      drop_rng_(world.rng("mock-pipeline-drops")),
      started_(world.now()) {}

Duration MockLatencyPipeline::stage_latency(const PipelineStage& s) {
  const double minutes = to_seconds(world_.now() - started_) / 60.0;
  return s.latency->sample(rng_) + from_microseconds(s.leak_us_per_min * minutes);
}

void MockLatencyPipeline::run_until(SimTime until) {
  until_ = until;
  measure_next();
  if (traffic_ && traffic_->traffic_hz > 0) {
    traffic_next();
  }
}

void MockLatencyPipeline::measure_next() {
  if (world_.now() >= until_) {
    return;
  }
  world_.scheduler().schedule_after(from_seconds(1.0 / config_.rate_hz), [this] { measure_next(); });
  const Duration since = world_.now() - started_;
  for (const auto& st : config_.stalls) {
    if (since >= st.at && since < st.at + st.length) {
      return;
    }
  }
  ++messages_;
  const HostTime measured = sim::to_host(world_.now());
  Duration through{0};
  for (const auto& s : config_.stages) {
    through += stage_latency(s);
  }
  // Decided on a stream of its own, after the latencies were drawn: dropping leaves the latencies
  // of the messages that arrive as they were.
  if (config_.drop_prob > 0 && drop_rng_.bernoulli(config_.drop_prob)) {
    ++dropped_;
    return;
  }
  world_.scheduler().schedule_after(through, [this, measured] { enter_link(measured); });
}

void MockLatencyPipeline::enter_link(HostTime measured) {
  // A single-server link: a message waits behind whatever (traffic included) holds it.
  const SimTime start = std::max(world_.now(), link_free_);
  const Duration service = config_.link_service ? config_.link_service->sample(rng_) : Duration{0};
  link_free_ = start + service;
  world_.scheduler().schedule_at(link_free_, [this, measured] { sink_({measured, sim::to_host(world_.now())}); });
}

void MockLatencyPipeline::traffic_next() {
  if (world_.now() >= until_) {
    return;
  }
  ++traffic_messages_;
  link_free_ = std::max(world_.now(), link_free_) + traffic_->service->sample(traffic_rng_);
  // Poisson arrivals: exponential gaps.
  const double gap_s = -std::log(1.0 - traffic_rng_.uniform()) / traffic_->traffic_hz;
  world_.scheduler().schedule_after(from_seconds(gap_s), [this] { traffic_next(); });
}

}  // namespace timerig::procedures::conditions
