#include "drivers/can/mock_can_bus.hpp"

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"

namespace timerig::can {

MockCanBus::MockCanBus(sim::SimWorld& world, double bitrate) : world_(world), bitrate_(bitrate) {}

Duration MockCanBus::wire_time(const CanFrame& f) const {
  const double bits_before_stuffing = (f.extended ? 54.0 : 34.0) + 8.0 * f.len;
  const double bits =
      bits_before_stuffing + std::floor((bits_before_stuffing - 1.0) / 4.0) + 13.0;  // stuffing, EOF, IFS
  return from_seconds(bits / bitrate_);
}

void MockCanBus::send(const CanFrame& frame) {
  if (state_ == BusState::bus_off) {
    throw DeviceError("mock CAN bus: controller is bus-off, cannot send", /*lost=*/true);
  }
  ++counters_.frames_sent;
  transmit(kHost, frame);
}

std::optional<CanFrame> MockCanBus::receive() {
  if (rx_.empty()) {
    return std::nullopt;
  }
  CanFrame f = rx_.front();
  rx_.pop_front();
  return f;
}

int MockCanBus::attach(NodeReceiver receiver) {
  nodes_.push_back(std::move(receiver));
  return static_cast<int>(nodes_.size()) - 1;
}

void MockCanBus::node_send(int node, const CanFrame& frame) { transmit(node, frame); }

void MockCanBus::transmit(int from, CanFrame frame) {
  const SimTime start = std::max(world_.now(), bus_free_);
  const SimTime done = start + wire_time(frame);
  bus_free_ = done;
  world_.scheduler().schedule_at(done, [this, from, frame, done]() mutable {
    for (int i = 0; i < static_cast<int>(nodes_.size()); ++i) {
      if (i != from) {
        nodes_[static_cast<std::size_t>(i)](frame);
      }
    }
    if (state_ != BusState::bus_off && passes(filters_, frame)) {
      frame.echo = from == kHost;
      frame.received = sim::to_host(done);
      ++counters_.frames_received;
      rx_.push_back(frame);
    }
  });
}

}  // namespace timerig::can
