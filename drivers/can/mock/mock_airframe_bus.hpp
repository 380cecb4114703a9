#pragma once
// The simulated bus of a mocked bench with the airframe on it: a MockCanBus carrying one simulated
// ESC per motor, each from the motor's `mock:` block (its truth), its photodiode on the rig input
// the airframe's tachometer names. Tests reach the ESCs' truth through escs().

#include <memory>
#include <vector>

#include "core/config/airframe.hpp"
#include "drivers/can/mock/mock_can_bus.hpp"
#include "drivers/can/mock/mock_esc.hpp"

namespace timerig::can::mock {

class MockAirframeBus final : public CanBus {
 public:
  /// `airframe` null: the bus alone.
  MockAirframeBus(sim::SimWorld& world, double bitrate, const config::Airframe* airframe);

  void send(const CanFrame& frame) override { bus_.send(frame); }
  std::optional<CanFrame> receive() override { return bus_.receive(); }
  void set_filters(std::vector<CanFilter> filters) override { bus_.set_filters(std::move(filters)); }
  [[nodiscard]] BusState state() const override { return bus_.state(); }
  [[nodiscard]] BusCounters counters() const override { return bus_.counters(); }
  [[nodiscard]] std::string name() const override { return bus_.name(); }

  [[nodiscard]] MockCanBus& bus() { return bus_; }
  [[nodiscard]] const std::vector<std::unique_ptr<MockEsc>>& escs() const { return escs_; }

 private:
  MockCanBus bus_;
  std::vector<std::unique_ptr<MockEsc>> escs_;  // go before the bus they are attached to
};

}  // namespace timerig::can::mock
