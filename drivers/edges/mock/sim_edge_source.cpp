#include "drivers/edges/mock/sim_edge_source.hpp"

#include <algorithm>
#include <cmath>

#include "core/sim/wiring.hpp"

namespace timerig::drivers {

SimEdgeSource::SimEdgeSource(sim::SimWorld& world, const std::string& line, std::string name, SimStamping stamping)
    : world_(world),
      line_(world.line(line)),
      name_(std::move(name)),
      stamping_(stamping),
      rng_(world.rng("host.edges." + line)) {
  line_.subscribe([this](SimTime when, double level) {
    const bool rising = level > 0.5 && last_level_ <= 0.5;
    const bool falling = level <= 0.5 && last_level_ > 0.5;
    last_level_ = level;
    if (!rising && !(falling && !stamping_.rising_only)) {
      return;
    }
    const double late_ns = std::max(0.0, static_cast<double>(stamping_.latency.count()) +
                                             rng_.normal(0.0, static_cast<double>(stamping_.jitter.count())));
    const std::int64_t q = std::max<std::int64_t>(1, stamping_.resolution.count());
    HostEdge e;
    // The simulated host clock is true time: only a mock may make this conversion.
    e.canonical = sim::to_host(SimTime::from_ns((when.ns() + std::llround(late_ns)) / q * q));
    e.source = e.canonical;
    e.canonical_valid = true;
    e.uncertainty = stamping_.reported_sigma.value_or(stamping_.jitter);
    e.polarity = rising ? Polarity::rising : Polarity::falling;
    e.sequence = ++sequence_;
    e.source_name = name_;
    edges_.push_back(e);
  });
}

std::vector<HostEdge> SimEdgeSource::take_edges() {
  line_.forget_before(world_.now());
  return std::exchange(edges_, {});
}

}  // namespace timerig::drivers
