#pragma once
// Measures the latency t_publish - t_measure of every message of the bench's message pipeline (the
// simulated one on a simulated bench, the camera's frames on a real one) over a run, into a
// streaming histogram: p50/p99/p99.9 against an optional p99 limit, under the session's conditions
// (loaded: competing mock traffic or real stressors; endurance: windowed p99 trend and memory).

#include <optional>

#include "core/record/record.hpp"
#include "session/session.hpp"

namespace timerig::procedures::pipeline_latency {

struct PipelineLatencyOptions {
  std::optional<Duration> duration;  ///< default: 60 s, or 1 h under endurance
  std::optional<double> p99_limit_ms;
};

record::Record run(Session& session, const PipelineLatencyOptions& options);

}  // namespace timerig::procedures::pipeline_latency
