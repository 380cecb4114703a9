#pragma once
// A mock latency pipeline on the simulated clock: messages are measured at a fixed rate, pass
// through stages with their own latency distributions (each may leak: its latency grows by
// `leak_us_per_min` per simulated minute, the slow creep an endurance run must catch), then queue
// for a shared link that extra mock traffic also uses under `--conditions loaded`. The sink sees
// each message's measure and publish times, as an adapter would; the truth stays in here.
//
//   procedures:
//     pipeline_latency:
//       rate_hz: 30
//       stages:
//         - {name: readout, dist: fixed, value_us: 900}
//         - {name: driver_queue, dist: uniform, min_ms: 0.5, max_ms: 3, leak_us_per_min: 20}
//       link_service: {dist: fixed, value_us: 100}
//       stalls: [{at_s: 30, for_s: 2}]

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/config/bench.hpp"
#include "core/sim/sim_world.hpp"
#include "core/stats/distribution.hpp"
#include "procedures/conditions/load_generators.hpp"

namespace timerig::procedures::conditions {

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
};

/// {rate_hz, stages: [{name, <distribution>, leak_us_per_min}], link_service: <distribution>, stalls}
PipelineConfig parse_pipeline(const config::ConfigNode& node);
/// The bench's `procedures.pipeline_latency`, else the camera's `mock.pipeline` stages at its fps
/// and with its `drop_prob`.
PipelineConfig pipeline_from_bench(const config::Bench& bench);

struct Delivery {
  HostTime measured;   ///< t_measure: when the world was in the message's state
  HostTime published;  ///< t_publish: when the message left the pipeline
};

class MockLatencyPipeline {
 public:
  using Sink = std::function<void(const Delivery&)>;

  MockLatencyPipeline(sim::SimWorld& world, PipelineConfig config, std::optional<MockTraffic> traffic, Sink sink);
  /// Schedules measurements from now until `until` (and traffic over the same span).
  void run_until(SimTime until);

  [[nodiscard]] std::uint64_t messages() const { return messages_; }
  [[nodiscard]] std::uint64_t traffic_messages() const { return traffic_messages_; }
  /// Messages measured but dropped on the way (never published).
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }
  [[nodiscard]] const PipelineConfig& config() const { return config_; }

 private:
  void measure_next();
  void traffic_next();
  void enter_link(HostTime measured);
  [[nodiscard]] Duration stage_latency(const PipelineStage& s);

  sim::SimWorld& world_;
  PipelineConfig config_;
  std::optional<MockTraffic> traffic_;
  Sink sink_;
  sim::Rng rng_;
  sim::Rng traffic_rng_;
  sim::Rng drop_rng_;
  SimTime started_{};
  SimTime until_{};
  SimTime link_free_{};
  std::uint64_t messages_ = 0;
  std::uint64_t traffic_messages_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace timerig::procedures::conditions
