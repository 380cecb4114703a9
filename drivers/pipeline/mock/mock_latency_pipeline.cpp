#include "drivers/pipeline/mock/mock_latency_pipeline.hpp"

#include <cmath>
#include <stdexcept>

namespace timerig::drivers::pipeline {

MockLatencyPipeline::MockLatencyPipeline(sim::SimWorld& world, PipelineConfig config)
    : world_(world),
      config_(std::move(config)),
      rng_(world.rng("mock-pipeline")),
      traffic_rng_(world.rng("mock-pipeline-traffic")),
      drop_rng_(world.rng("mock-pipeline-drops")) {}

std::unique_ptr<MessagePipeline> open_mock_pipeline(sim::SimWorld& world, const config::Bench& bench) {
  return std::make_unique<MockLatencyPipeline>(world, pipeline_from_bench(bench));
}

nlohmann::json MockLatencyPipeline::stages() const {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : config_.stages) {
    out.push_back({{"name", s.name}, {"distribution", s.latency->describe()}});
  }
  return out;
}

void MockLatencyPipeline::stop() { *running_ = false; }

Duration MockLatencyPipeline::stage_latency(const PipelineStage& s) {
  const double minutes = to_seconds(world_.now() - started_) / 60.0;
  return s.latency->sample(rng_) + from_microseconds(s.leak_us_per_min * minutes);
}

void MockLatencyPipeline::start(HostTime until, Sink sink, const std::optional<LinkTraffic>& traffic) {
  if (started_once_) {
    throw std::logic_error("the simulated pipeline runs once per session");
  }
  started_once_ = true;
  *running_ = true;
  sink_ = std::move(sink);
  traffic_ = traffic;
  started_ = world_.now();
  until_ = sim::to_sim(until);
  measure_next();
  if (traffic_ && traffic_->traffic_hz > 0) {
    traffic_next();
  }
}

void MockLatencyPipeline::measure_next() {
  if (world_.now() >= until_ || !*running_) {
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
  world_.scheduler().schedule_at(link_free_, [this, measured, running = running_] {
    if (*running) {
      sink_({measured, sim::to_host(world_.now())});
    }
  });
}

void MockLatencyPipeline::traffic_next() {
  if (world_.now() >= until_ || !*running_) {
    return;
  }
  ++traffic_messages_;
  link_free_ = std::max(world_.now(), link_free_) + traffic_->service->sample(traffic_rng_);
  // Poisson arrivals: exponential gaps.
  const double gap_s = -std::log(1.0 - traffic_rng_.uniform()) / traffic_->traffic_hz;
  world_.scheduler().schedule_after(from_seconds(gap_s), [this] { traffic_next(); });
}

}  // namespace timerig::drivers::pipeline
