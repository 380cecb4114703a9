#pragma once
// An LED (or any pulse) driven straight onto a wire of the simulated world, without a rig: the
// stand-in for an LED on an untimed GPIO. The edge lands at the requested time plus a normal jitter
// of `jitter_us`; the driver cannot see that jitter, so it reports the requested time as fired,
// with the jitter as its uncertainty.

#include <cstdint>
#include <string>
#include <vector>

#include "core/sim/sim_world.hpp"
#include "drivers/output/pulse_output.hpp"

namespace timerig::drivers {

class MockPulseOutput final : public PulseOutput {
 public:
  MockPulseOutput(sim::SimWorld& world, std::string line, Duration jitter);

  [[nodiscard]] std::string name() const override { return "mock:" + line_name_; }
  std::uint32_t schedule(HostTime at, Duration width) override;
  std::vector<FiredPulse> take_fired() override;
  [[nodiscard]] Duration lead_time() const override { return Duration{0}; }

  /// Test-only: the true rising edges, in firing order.
  [[nodiscard]] const std::vector<SimTime>& truth_edges() const { return truth_edges_; }

 private:
  sim::SimWorld& world_;
  std::string line_name_;
  sim::SimLine& line_;
  Duration jitter_;
  sim::Rng rng_;
  std::uint32_t next_id_ = 1;
  std::vector<FiredPulse> fired_;
  std::vector<SimTime> truth_edges_;
};

}  // namespace timerig::drivers
