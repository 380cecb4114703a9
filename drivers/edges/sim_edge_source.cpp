#include "drivers/edges/sim_edge_source.hpp"

#include <algorithm>
#include <cmath>

#include "core/sim/wiring.hpp"

namespace timerig::drivers {

SimHostEdgeSource::SimHostEdgeSource(sim::SimWorld& world, const std::string& line, std::string name,
                                     SimHostStamping stamping)
    : name_(std::move(name)), stamping_(stamping), rng_(world.rng("host.edges." + line)) {
  world.line(line).subscribe([this](SimTime when, double level) {
    const bool rising = level > 0.5 && last_level_ <= 0.5;
    const bool falling = level <= 0.5 && last_level_ > 0.5;
    last_level_ = level;
    if (!rising && !falling) {
      return;
    }
    const double late_ns = std::max(0.0, static_cast<double>(stamping_.latency.count()) +
                                             rng_.normal(0.0, static_cast<double>(stamping_.jitter.count())));
    HostEdge e;
    // The simulated host clock is true time: only a mock may make this conversion.
    e.canonical = sim::to_host(when) + Duration{std::llround(late_ns)};
    e.source = e.canonical;
    e.canonical_valid = true;
    e.uncertainty = stamping_.jitter;
    e.polarity = rising ? Polarity::rising : Polarity::falling;
    e.sequence = ++sequence_;
    e.source_name = name_;
    edges_.push_back(e);
  });
}

}  // namespace timerig::drivers
