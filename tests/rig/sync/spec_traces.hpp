#pragma once
// The link and clock conditions the rig's clock sync is specified for: drift +-50 ppm, jitter
// 200 us per direction, 3 % RTT spikes of 20-50 ms, exchanges on the default schedule.

#include <cstdint>

#include "rig/sync/exchange_trace.hpp"
#include "rig/sync/sync_schedule.hpp"

namespace timerig::rig::testing {

inline TraceParams spec_trace(double drift_ppm, std::uint64_t seed, Duration length = seconds(600)) {
  TraceParams p;
  p.clock = {.offset_s = 1234.5, .drift_ppm = drift_ppm, .random_walk_ppm = 0.0};
  p.link.latency = microseconds(500);
  p.link.jitter = microseconds(200);
  p.link.spike_prob = 0.03;
  p.link.spike_min = milliseconds(20);
  p.link.spike_max = milliseconds(50);
  p.rate_hz = kDefaultSyncSchedule.rate_hz;
  p.burst = kDefaultSyncSchedule.burst;
  p.burst_gap = kDefaultSyncSchedule.burst_gap;
  p.length = length;
  p.seed = seed;
  return p;
}

}  // namespace timerig::rig::testing
