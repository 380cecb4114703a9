#include "drivers/can/tacho/sim_line_edge_source.hpp"

namespace timerig::can::tacho {

SimLineEdgeSource::SimLineEdgeSource(sim::SimWorld& world, const std::string& line, Duration resolution)
    : world_(world), line_(world.line(line)), name_(line + " (mock capture)"), resolution_(resolution) {
  line_.subscribe([this](SimTime when, double level) {
    if (level > 0.5) {
      const std::int64_t q = resolution_.count();
      const HostTime stamp = sim::to_host(SimTime::from_ns(when.ns() / q * q));
      pending_.push_back(
          drivers::HostEdge{stamp, stamp, true, resolution_, drivers::Polarity::rising, ++sequence_, name_});
    }
  });
}

std::vector<drivers::HostEdge> SimLineEdgeSource::take_edges() {
  std::vector<drivers::HostEdge> out;
  out.swap(pending_);
  line_.forget_before(world_.now());
  return out;
}

}  // namespace timerig::can::tacho
