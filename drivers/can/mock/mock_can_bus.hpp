#pragma once
// A simulated CAN bus on the world's scheduler. Each party (the host, each mock node) queues its
// frames in send order; whenever the bus goes idle, the head frames of all parties arbitrate and
// the lowest identifier wins (bitwise arbitration: dominant 0s win; on equal base identifiers a
// standard frame beats an extended one), holds the bus for its wire time at the configured
// bitrate, and arrives at every other party when its last bit is on the wire. So a busy bus delays
// low-priority frames, as on a real one. The host side is the CanBus interface; mock devices attach as
// nodes and see everything the host sends. The host receives its own frames back as echoes
// (SocketCAN's CAN_RAW_RECV_OWN_MSGS), stamped when they left the wire.

#include <deque>
#include <functional>
#include <map>
#include <vector>

#include "core/sim/sim_world.hpp"
#include "drivers/can/can_bus.hpp"

namespace timerig::can {

class MockCanBus final : public CanBus {
 public:
  using NodeReceiver = std::function<void(const CanFrame&)>;

  explicit MockCanBus(sim::SimWorld& world, double bitrate = 1e6);

  void send(const CanFrame& frame) override;
  std::optional<CanFrame> receive() override;
  void set_filters(std::vector<CanFilter> filters) override { filters_ = std::move(filters); }
  [[nodiscard]] BusState state() const override { return state_; }
  [[nodiscard]] BusCounters counters() const override { return counters_; }
  [[nodiscard]] std::string name() const override { return "mock"; }

  /// A mock node: `receiver` sees every frame the host (or another node) puts on the bus.
  /// Returns the node's handle for node_send().
  int attach(NodeReceiver receiver);
  /// A mock node transmits: the frame reaches the host and the other nodes after its wire time.
  void node_send(int node, const CanFrame& frame);
  /// Fault injection: the host's controller goes bus-off from now on.
  void force_bus_off() { state_ = BusState::bus_off; }

  /// Wire time of a frame: an extended data frame is 67 bits + 8 per byte, plus worst-case stuffing.
  [[nodiscard]] Duration wire_time(const CanFrame& f) const;

 private:
  static constexpr int kHost = -1;
  void transmit(int from, CanFrame frame);
  /// Arbitration among the queued head frames when the bus is idle; starts the winner.
  void arbitrate();
  void deliver(int from, CanFrame frame, SimTime done);

  sim::SimWorld& world_;
  double bitrate_;
  bool busy_ = false;
  std::map<int, std::deque<CanFrame>> queued_;  // per party, send order
  std::vector<NodeReceiver> nodes_;
  std::vector<CanFilter> filters_;
  std::deque<CanFrame> rx_;
  BusState state_ = BusState::active;
  BusCounters counters_;
};

}  // namespace timerig::can
