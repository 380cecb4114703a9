#include "drivers/can/tacho/sim_line_edge_source.hpp"

namespace timerig::can::tacho {

SimLineEdgeSource::SimLineEdgeSource(sim::SimWorld& world, const std::string& line, Duration resolution)
    : world_(world), line_(world.line(line)), resolution_(resolution) {
  line_.subscribe([this](SimTime when, double level) {
    if (level > 0.5) {
      const std::int64_t q = resolution_.count();
      pending_.push_back(sim::to_host(SimTime::from_ns(when.ns() / q * q)));
    }
  });
}

std::vector<HostTime> SimLineEdgeSource::take_edges() {
  std::vector<HostTime> out;
  out.swap(pending_);
  line_.forget_before(world_.now());
  return out;
}

}  // namespace timerig::can::tacho
