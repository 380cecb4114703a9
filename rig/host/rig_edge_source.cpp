#include "rig/host/rig_edge_source.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::rig::host {

RigCapturedEdgeSource::RigCapturedEdgeSource(RigDevice& rig, std::uint8_t channel, std::uint8_t edges, std::string name)
    : rig_(rig), channel_(channel), name_(name.empty() ? fmt::format("rig.in{}", channel) : std::move(name)) {
  RigClient& client = rig_.client();
  if (client.identified() && channel >= client.identity().input_channels) {
    throw BadInput(fmt::format("rig {} has {} input channels; input {} does not exist", client.identity().serial,
                               client.identity().input_channels, channel));
  }
  const std::uint32_t hz = client.identified() ? client.identity().timer_hz : 1000000;
  // A stamp truncated to a tick is uniform over one tick: sigma = tick / sqrt(12).
  tick_sigma_ = Duration{std::llround(1e9 / static_cast<double>(hz) / std::sqrt(12.0))};
  client.configure_input(channel, edges);
  missed_at_open_ = client.stats().edge_events_missed;
}

std::uint64_t RigCapturedEdgeSource::number(const RigEdge& e) {
  if (!last_seq_) {
    sequence_ = 1;
  } else if (e.resets_seen != last_resets_) {
    sequence_ += 2;  // a new boot numbers from 0 again: leave a gap, the edges do not continue
  } else {
    // The rig's numbering (all inputs) plus the edges its log dropped: one more per logged edge,
    // more where edges were lost on the rig or on the link (or went to another input).
    const auto step = static_cast<std::int16_t>(static_cast<std::uint16_t>(e.seq - *last_seq_));
    const auto dropped = static_cast<std::int64_t>(e.dropped) - static_cast<std::int64_t>(*last_dropped_);
    if (dropped > 0) {
      lost_ += static_cast<std::uint64_t>(dropped);
    }
    sequence_ =
        static_cast<std::uint64_t>(static_cast<std::int64_t>(sequence_) + step + std::max<std::int64_t>(0, dropped));
  }
  last_seq_ = e.seq;
  last_dropped_ = e.dropped;
  last_resets_ = e.resets_seen;
  return sequence_;
}

std::vector<drivers::RigEdge> RigCapturedEdgeSource::take_edges() {
  std::vector<drivers::RigEdge> out;
  link_lost_ = rig_.client().stats().edge_events_missed - missed_at_open_;
  const std::uint64_t resets_now = rig_.client().stats().resets_seen;
  for (const RigEdge& e : rig_.take_edges(channel_)) {
    drivers::RigEdge edge;
    edge.source = e.stamp;
    edge.polarity = e.edge == protocol::Edge::falling ? drivers::Polarity::falling : drivers::Polarity::rising;
    edge.sequence = number(e);
    edge.source_name = name_;
    edge.uncertainty = tick_sigma_;
    const SyncEstimate newest = rig_.sync().estimate(e.arrival);
    if (!newest.empty && e.resets_seen == resets_now) {
      edge.canonical = newest.model.invert(e.stamp);
      const SyncEstimate at_edge = rig_.sync().estimate(edge.canonical);
      const double sigma =
          std::hypot(static_cast<double>(at_edge.uncertainty.count()), static_cast<double>(tick_sigma_.count()));
      edge.uncertainty = Duration{std::llround(sigma)};
      edge.canonical_valid = true;
    } else {
      ++unconverted_;
    }
    out.push_back(std::move(edge));
  }
  return out;
}

}  // namespace timerig::rig::host
