#pragma once
// The message-pipeline capability: a source of messages on the bench, each with the time the world
// was in its state (t_measure) and the time it left the pipeline (t_publish). `pipeline-latency`
// histograms t_publish - t_measure and `monitor` watches it live; both see a pipeline through this
// interface only, whichever backend the session opened:
//
//   mock/    the simulated pipeline of a simulated bench (`procedures.pipeline_latency`, else the
//            camera's `mock.pipeline` stages): stages with latency distributions, leaks, stalls and
//            a shared link that `--conditions loaded` fills with traffic
//   camera/  the bench camera on a real bench: every frame's host arrival minus its driver stamp

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/stats/distribution.hpp"
#include "core/time/timestamp.hpp"

namespace timerig::drivers::pipeline {

struct Delivery {
  HostTime measured;   ///< t_measure: when the world was in the message's state (a frame's driver stamp)
  HostTime published;  ///< t_publish: when the message left the pipeline (a frame's host arrival)
};

/// Competing traffic on a simulated pipeline's shared link (`load.mock` under `--conditions loaded`).
struct LinkTraffic {
  double traffic_hz = 0;           ///< Poisson arrivals
  stats::DistributionPtr service;  ///< time each traffic message holds the shared link
};

struct PipelineCounters {
  std::uint64_t published = 0;  ///< messages that reached the sink
  std::uint64_t lost = 0;       ///< messages measured but never published (dropped frames)
  std::uint64_t traffic = 0;    ///< competing traffic messages that held the link
};

class MessagePipeline {
 public:
  using Sink = std::function<void(const Delivery&)>;

  virtual ~MessagePipeline() = default;

  /// What feeds the messages, for records and the monitor's adapter name: "pipeline" (simulated)
  /// or "camera".
  [[nodiscard]] virtual std::string source() const = 0;
  /// The camera whose frames the pipeline carries (its model), or empty.
  [[nodiscard]] virtual std::string camera_model() const = 0;
  /// The rate messages are measured at, in Hz, when the pipeline sets it (a simulated one); 0 when
  /// only the arrivals tell (a camera).
  [[nodiscard]] virtual double rate_hz() const = 0;

  /// Publishes every message measured from now until `until` to `sink`, from inside the runtime's
  /// waits; `traffic` loads a simulated link (a pipeline without one refuses it). Once per pipeline.
  virtual void start(HostTime until, Sink sink, const std::optional<LinkTraffic>& traffic) = 0;
  /// Ends publishing: nothing reaches the sink after this. Safe to call twice.
  virtual void stop() = 0;
  /// How long after `until` a message measured before it may still be on its way.
  [[nodiscard]] virtual Duration in_flight_grace() const = 0;

  [[nodiscard]] virtual PipelineCounters counters() const = 0;
  /// The stages a message passes, [{name, distribution}], for a record.
  [[nodiscard]] virtual nlohmann::json stages() const = 0;
  /// What a record says of the source beyond the counters (a camera's name and frame counters), or null.
  [[nodiscard]] virtual nlohmann::json details() const = 0;
  /// One line for the operator after a run ("camera X: N frame(s), M without a driver stamp"), or
  /// empty when the counters say it all.
  [[nodiscard]] virtual std::string summary() const = 0;
};

}  // namespace timerig::drivers::pipeline
