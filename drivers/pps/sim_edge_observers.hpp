#pragma once
// Observers of a wire of the simulated world, standing in for the real edge stampers:
//  - SimHostEdgeSource: a kernel PPS/GPIO interrupt on the host, stamping canonical time late by a
//    latency with jitter (what /dev/ppsN or a gpiod line event would deliver);
//  - SimRigEdgeSource: an input-capture channel stamping edges on a free-running oscillator (the
//    rig's timer), optionally quantized to the timer's resolution.
// Both number their edges and keep nothing but what a real stamper would report.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/sim/oscillator.hpp"
#include "core/sim/sim_world.hpp"
#include "drivers/pps/edge.hpp"

namespace timerig::drivers {

struct SimHostStamping {
  Duration latency{0};
  Duration jitter{0};  ///< one sigma, normal, truncated so a stamp never precedes its edge
};

class SimHostEdgeSource final : public HostEdgeSource {
 public:
  SimHostEdgeSource(sim::SimWorld& world, const std::string& line, std::string name, SimHostStamping stamping);
  [[nodiscard]] std::string name() const override { return name_; }
  std::vector<HostEdge> take_edges() override { return std::exchange(edges_, {}); }
  [[nodiscard]] std::uint64_t lost_edges() const override { return 0; }

 private:
  std::string name_;
  SimHostStamping stamping_;
  sim::Rng rng_;
  double last_level_ = 0.0;
  std::uint64_t sequence_ = 0;
  std::vector<HostEdge> edges_;
};

class SimRigEdgeSource final : public RigEdgeSource {
 public:
  /// `rig_clock` is the rig's timer (shared with whatever else simulates the rig).
  SimRigEdgeSource(sim::SimWorld& world, sim::Oscillator& rig_clock, int channel, Duration resolution = Duration{1});
  [[nodiscard]] std::string name() const override { return name_; }
  std::vector<RigEdge> take_edges() override { return std::exchange(edges_, {}); }
  [[nodiscard]] std::uint64_t lost_edges() const override { return 0; }

 private:
  std::string name_;
  sim::Oscillator& clock_;
  Duration resolution_;
  double last_level_ = 0.0;
  std::uint64_t sequence_ = 0;
  std::vector<RigEdge> edges_;
};

}  // namespace timerig::drivers
