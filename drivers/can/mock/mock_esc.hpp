#pragma once
// A simulated DroneCAN ESC with its motor on the mock bus. It answers RawCommand like a real one:
// its own index of the command array sets the throttle, which becomes the motor's new target after
// the dead time. It sends esc.Status on its own telemetry clock (a fixed rate at a random phase),
// measuring the rpm only every `telemetry_hold` samples and repeating that value in between, each
// message leaving `telemetry_delay` after its sample. With a tachometer line it also lights a
// photodiode once per blade passage, from the same motor model.

#include <optional>
#include <string>

#include "core/config/airframe.hpp"
#include "core/sim/sim_world.hpp"
#include "drivers/can/dronecan/transfer.hpp"
#include "drivers/can/mock/mock_can_bus.hpp"
#include "drivers/can/mock/mock_motor_params.hpp"
#include "drivers/can/mock/motor_model.hpp"

namespace timerig::can::mock {

struct MockEscOptions {
  int blades = 2;
  /// The sim wire the photodiode drives (sim::rig_input_line(N)); none = no tachometer.
  std::optional<std::string> tacho_line;
};

class MockEsc {
 public:
  MockEsc(sim::SimWorld& world, MockCanBus& bus, const config::MotorConfig& motor, MockMotorParams params,
          MockEscOptions options);
  MockEsc(const MockEsc&) = delete;
  MockEsc& operator=(const MockEsc&) = delete;

  // Ground truth, for tests only.
  [[nodiscard]] const MotorModel& model() const { return model_; }
  [[nodiscard]] const MockMotorParams& params() const { return params_; }
  [[nodiscard]] double throttle() const { return throttle_; }

 private:
  void on_frame(const CanFrame& frame);
  void apply_target(double rpm);
  void telemetry_tick();
  void send_status(double rpm, double current);
  void schedule_next_edge();
  void edge();

  sim::SimWorld& world_;
  MockCanBus& bus_;
  config::MotorConfig motor_;
  MockMotorParams params_;
  MockEscOptions options_;
  MotorModel model_;
  sim::Rng rng_;
  int bus_handle_ = -1;
  dronecan::TransferReassembler reassembler_;
  double throttle_ = 0;
  double commanded_rpm_ = 0;
  std::uint64_t tick_ = 0;
  double held_rpm_ = 0;
  double held_current_ = 0;
  std::uint8_t transfer_id_ = 0;
  std::uint64_t blade_passages_ = 0;
  std::optional<sim::EventId> next_edge_;
  SimTime last_line_change_{};
};

}  // namespace timerig::can::mock
