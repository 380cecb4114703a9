#pragma once
// A capture input on a simulated wire: stamps each rising edge of `line` at its true instant,
// quantized to the capture timer's resolution (1 µs like the rig's input capture). It stands for a
// rig input channel whose edges have already been mapped to host time.

#include <vector>

#include "core/sim/sim_world.hpp"
#include "drivers/can/tacho/edge_source.hpp"

namespace timerig::can::tacho {

class SimLineEdgeSource final : public EdgeSource {
 public:
  SimLineEdgeSource(sim::SimWorld& world, const std::string& line, Duration resolution = microseconds(1));
  std::vector<HostTime> take_edges() override;

 private:
  sim::SimWorld& world_;
  sim::SimLine& line_;
  Duration resolution_;
  std::vector<HostTime> pending_;
};

}  // namespace timerig::can::tacho
