#pragma once
// An observer of a wire of the simulated world standing in for the host's edge stamper:
// SimHostEdgeSource is a kernel PPS/GPIO interrupt on the host, stamping canonical time late by a
// latency with jitter (what /dev/ppsN or a gpiod line event would deliver). It numbers its edges
// and keeps nothing but what a real stamper would report. (The rig's side is the sim rig itself,
// seen through rig::host::RigCapturedEdgeSource.)

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/sim/sim_world.hpp"
#include "drivers/edges/edge.hpp"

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

}  // namespace timerig::drivers
