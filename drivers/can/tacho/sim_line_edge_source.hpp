#pragma once
// The optical tachometer of a rig-less bench: a capture input that watches the simulated wire of a
// motor's photodiode and stamps each rising edge at its true instant, quantized to the capture
// timer's resolution (1 µs, like the rig's input capture), directly on the canonical clock. A bench
// with a rig takes the same edges from the rig's input capture instead
// (rig::host::RigCapturedEdgeSource), through its clock-sync estimate.

#include <string>
#include <vector>

#include "core/sim/sim_world.hpp"
#include "drivers/edges/edge.hpp"

namespace timerig::can::tacho {

class SimLineEdgeSource final : public drivers::HostEdgeSource {
 public:
  SimLineEdgeSource(sim::SimWorld& world, const std::string& line, Duration resolution = microseconds(1));
  [[nodiscard]] std::string name() const override { return name_; }
  std::vector<drivers::HostEdge> take_edges() override;
  [[nodiscard]] std::uint64_t lost_edges() const override { return 0; }

 private:
  sim::SimWorld& world_;
  sim::SimLine& line_;
  std::string name_;
  Duration resolution_;
  std::uint64_t sequence_ = 0;
  std::vector<drivers::HostEdge> pending_;
};

}  // namespace timerig::can::tacho
