#include "drivers/output/mock/mock_pulse_output.hpp"

#include <algorithm>

namespace timerig::drivers {

MockPulseOutput::MockPulseOutput(sim::SimWorld& world, std::string line, Duration jitter)
    : world_(world),
      line_name_(std::move(line)),
      line_(world.line(line_name_)),
      jitter_(jitter),
      rng_(world.rng("led." + line_name_)) {}

std::uint32_t MockPulseOutput::schedule(HostTime at, Duration width) {
  const std::uint32_t id = next_id_++;
  const SimTime now = world_.now();
  const SimTime requested = sim::to_sim(at);
  const bool late = requested < now;
  const SimTime edge = std::max(now, (late ? now : requested) + from_seconds(rng_.normal(0.0, to_seconds(jitter_))));
  FiredPulse pulse;
  pulse.id = id;
  pulse.fired = late ? sim::to_host(now) : at;
  pulse.uncertainty = jitter_;
  pulse.width = width;
  pulse.late = late;
  world_.scheduler().schedule_at(edge, [this, pulse, edge] {
    line_.set(edge, 1.0);
    truth_edges_.push_back(edge);
    fired_.push_back(pulse);
  });
  world_.scheduler().schedule_at(edge + width, [this, edge, width] { line_.set(edge + width, 0.0); });
  return id;
}

std::vector<FiredPulse> MockPulseOutput::take_fired() {
  std::vector<FiredPulse> out;
  out.swap(fired_);
  return out;
}

}  // namespace timerig::drivers
