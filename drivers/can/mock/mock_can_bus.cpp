#include "drivers/can/mock/mock_can_bus.hpp"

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

namespace {
/// Orders frames as CAN arbitration does: identifier bits from the most significant, a standard
/// frame's 11 bits aligned with an extended frame's base identifier, and on a tie the standard
/// frame first (its IDE bit is dominant).
std::uint64_t arbitration_key(const CanFrame& f) {
  if (f.extended) {
    return (static_cast<std::uint64_t>(f.id & 0x1FFFFFFFu) << 1) | 1u;
  }
  return static_cast<std::uint64_t>(f.id & 0x7FFu) << 19;
}
}  // namespace

void MockCanBus::transmit(int from, CanFrame frame) {
  queued_[from].push_back(frame);
  if (!busy_) {
    arbitrate();
  }
}

void MockCanBus::arbitrate() {
  auto winner = queued_.end();
  for (auto it = queued_.begin(); it != queued_.end(); ++it) {
    if (!it->second.empty() &&
        (winner == queued_.end() || arbitration_key(it->second.front()) < arbitration_key(winner->second.front()))) {
      winner = it;
    }
  }
  if (winner == queued_.end()) {
    return;
  }
  const int from = winner->first;
  CanFrame frame = winner->second.front();
  winner->second.pop_front();
  busy_ = true;
  const SimTime done = world_.now() + wire_time(frame);
  world_.scheduler().schedule_at(done, [this, from, frame, done] {
    busy_ = false;
    deliver(from, frame, done);
    arbitrate();
  });
}

void MockCanBus::deliver(int from, CanFrame frame, SimTime done) {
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
}

}  // namespace timerig::can
