#pragma once
// The mock edge stamper: an observer of a wire of the simulated world that stamps its edges on the
// canonical clock the way a real stamper would. A kernel PPS or GPIO interrupt on the host stamps
// late by a latency with jitter (what /dev/ppsN or a gpiod line event would deliver); a capture
// input stamps at the edge itself, quantized to its timer's tick (a rig-less bench's tachometer).
// It numbers its edges and keeps nothing but what a real stamper would report. (The rig's own
// capture is the sim rig itself, seen through rig::host::RigCapturedEdgeSource.)

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/sim/sim_world.hpp"
#include "drivers/edges/edge.hpp"

namespace timerig::drivers {

struct SimStamping {
  Duration latency{0};
  Duration jitter{0};      ///< one sigma, normal, truncated so a stamp never precedes its edge
  Duration resolution{1};  ///< stamps are truncated to a multiple of this (a capture timer's tick)
  bool rising_only = false;
  /// One sigma the stamper reports with each edge (default: `jitter`).
  std::optional<Duration> reported_sigma;
};

class SimEdgeSource final : public HostEdgeSource {
 public:
  SimEdgeSource(sim::SimWorld& world, const std::string& line, std::string name, SimStamping stamping);
  [[nodiscard]] std::string name() const override { return name_; }
  /// The edges since the last call; the wire's history before now is let go (nothing reads it back).
  std::vector<HostEdge> take_edges() override;
  [[nodiscard]] std::uint64_t lost_edges() const override { return 0; }

 private:
  sim::SimWorld& world_;
  sim::SimLine& line_;
  std::string name_;
  SimStamping stamping_;
  sim::Rng rng_;
  double last_level_ = 0.0;
  std::uint64_t sequence_ = 0;
  std::vector<HostEdge> edges_;
};

/// The capture of a rig-less simulated bench: rising edges of `line` at their instant, to 1 us.
inline SimStamping sim_capture_stamping() {
  return SimStamping{.resolution = microseconds(1), .rising_only = true, .reported_sigma = microseconds(1)};
}

}  // namespace timerig::drivers
