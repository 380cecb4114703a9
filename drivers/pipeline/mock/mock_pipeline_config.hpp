#pragma once
// What the simulated pipeline is made of, as a simulated bench declares it: measured at a fixed
// rate, through stages with their own latency distributions (each may leak: its latency grows by
// `leak_us_per_min` per simulated minute, the slow creep an endurance run must catch), then a
// shared link, with spans in which the source publishes nothing.
//
//   procedures:
//     pipeline_latency:
//       rate_hz: 30
//       stages:
//         - {name: readout, dist: fixed, value_us: 900}
//         - {name: driver_queue, dist: uniform, min_ms: 0.5, max_ms: 3, leak_us_per_min: 20}
//       link_service: {dist: fixed, value_us: 100}
//       stalls: [{at_s: 30, for_s: 2}]
//
// Without that section the camera's `mock.pipeline` stages are the pipeline, at its `fps` and with
// its `drop_prob`.

#include <string>
#include <vector>

#include "core/config/bench.hpp"
#include "core/stats/distribution.hpp"

namespace timerig::drivers::pipeline {

struct PipelineStage {
  std::string name;
  stats::DistributionPtr latency;
  double leak_us_per_min = 0;
};

/// A span in which the source publishes nothing (a hung driver): what staleness alarms are for.
struct Stall {
  Duration at;
  Duration length;
};

struct PipelineConfig {
  double rate_hz = 30;
  std::vector<Stall> stalls;
  std::vector<PipelineStage> stages;
  stats::DistributionPtr link_service;  ///< nullptr: the link adds only queueing behind traffic
  /// Probability that a measured message never arrives (a camera's dropped frame): the camera's
  /// `mock.drop_prob` when the pipeline is the camera's.
  double drop_prob = 0;
  /// The model of the bench's camera, whose frames the simulated pipeline stands for (empty without one).
  std::string camera_model;
};

/// {rate_hz, stages: [{name, <distribution>, leak_us_per_min}], link_service: <distribution>, stalls}
PipelineConfig parse_pipeline(const config::ConfigNode& node);
/// The bench's `procedures.pipeline_latency`, else the camera's `mock.pipeline` stages at its fps
/// and with its `drop_prob`; BadInput when the bench has neither.
PipelineConfig pipeline_from_bench(const config::Bench& bench);

}  // namespace timerig::drivers::pipeline
