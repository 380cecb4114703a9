#include "drivers/pipeline/mock/mock_pipeline_config.hpp"

#include "core/errors.hpp"

namespace timerig::drivers::pipeline {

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

/// A simulated bench's pipeline stands for its camera's frames, when it has a camera.
std::string camera_model(const config::Bench& bench) {
  return bench.has("camera") ? bench.device("camera").node.string_or("model", "mock") : std::string();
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
      auto c = parse_pipeline(*p);
      c.camera_model = camera_model(bench);
      return c;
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
        c.camera_model = camera_model(bench);
        return c;
      }
    }
  }
  throw BadInput(bench.file() +
                 ": no latency pipeline: add procedures.pipeline_latency {rate_hz, stages} or camera.mock.pipeline");
}

}  // namespace timerig::drivers::pipeline
