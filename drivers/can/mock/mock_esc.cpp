#include "drivers/can/mock/mock_esc.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/can/dronecan/esc_messages.hpp"

namespace timerig::can::mock {

namespace {
constexpr Duration kPulseWidth = microseconds(20);
}

MockEsc::MockEsc(sim::SimWorld& world, MockCanBus& bus, const config::MotorConfig& motor, MockMotorParams params,
                 MockEscOptions options)
    : world_(world),
      bus_(bus),
      motor_(motor),
      params_(params),
      options_(std::move(options)),
      model_({.tau_up = params.tau_up, .tau_down = params.tau_down, .rpm_max = params.rpm_max}),
      rng_(world.rng("mock_esc." + motor.serial)) {
  reassembler_.accept(dronecan::kRawCommandId, dronecan::kRawCommandSignature);
  bus_handle_ = bus_.attach([this](const CanFrame& f) { on_frame(f); });
  // The ESC's telemetry clock runs from its own power-up: a random phase against everything else.
  const Duration period = from_seconds(1.0 / params_.telemetry_hz);
  world_.scheduler().schedule_after(from_seconds(rng_.uniform(0.0, to_seconds(period))), [this] { telemetry_tick(); });
}

void MockEsc::on_frame(const CanFrame& frame) {
  auto transfer = reassembler_.push(frame);
  if (!transfer) {
    return;
  }
  const auto cmd = dronecan::decode_raw_command(transfer->payload);
  if (!cmd || motor_.esc_index >= static_cast<int>(cmd->cmd.size())) {
    return;
  }
  if (params_.stuck_at && world_.now().since_epoch() >= *params_.stuck_at) {
    return;  // a stuck ESC: keeps doing what it last did
  }
  throttle_ = std::max(0.0, dronecan::raw_to_throttle(cmd->cmd[static_cast<std::size_t>(motor_.esc_index)]));
  const double rpm = std::min(throttle_ * params_.rpm_per_throttle, params_.rpm_max);
  if (rpm != commanded_rpm_) {
    commanded_rpm_ = rpm;
    world_.scheduler().schedule_after(params_.dead_time, [this, rpm] { apply_target(rpm); });
  }
}

void MockEsc::apply_target(double rpm) {
  model_.set_target(world_.now(), rpm);
  if (options_.tacho_line) {
    schedule_next_edge();
  }
}

void MockEsc::telemetry_tick() {
  const SimTime now = world_.now();
  if (tick_ % static_cast<std::uint64_t>(params_.telemetry_hold) == 0) {
    const double rpm = model_.rpm_at(now);
    held_rpm_ = std::round(rpm + rng_.normal(0.0, params_.noise_rpm));
    held_current_ = params_.current_at_max_a * std::pow(rpm / params_.rpm_max, 3.0);
  }
  ++tick_;
  const bool lost = params_.telemetry_loss_at && now.since_epoch() >= *params_.telemetry_loss_at;
  if (!lost) {
    const double rpm = held_rpm_;
    const double current = held_current_;
    world_.scheduler().schedule_after(params_.telemetry_delay, [this, rpm, current] { send_status(rpm, current); });
  }
  world_.scheduler().schedule_after(from_seconds(1.0 / params_.telemetry_hz), [this] { telemetry_tick(); });
}

void MockEsc::send_status(double rpm, double current) {
  dronecan::EscStatus s;
  s.error_count = 0;
  s.voltage = static_cast<float>(params_.voltage_v - 0.02 * current);
  s.current = static_cast<float>(current);
  s.temperature_k = static_cast<float>(273.15 + 30.0 + 0.2 * current);
  s.rpm = static_cast<std::int32_t>(std::max(0.0, rpm));
  s.power_rating_pct = static_cast<std::uint8_t>(std::lround(100.0 * throttle_));
  s.esc_index = static_cast<std::uint8_t>(motor_.esc_index);
  const dronecan::FrameId id{.priority = dronecan::kPriorityMedium,
                             .data_type_id = dronecan::kEscStatusId,
                             .source_node_id = static_cast<std::uint8_t>(motor_.esc_node_id)};
  for (const auto& f : dronecan::encode_message_transfer(id, dronecan::kEscStatusSignature, transfer_id_, encode(s))) {
    bus_.node_send(bus_handle_, f);
  }
  transfer_id_ = static_cast<std::uint8_t>((transfer_id_ + 1U) & 0x1FU);
}

void MockEsc::schedule_next_edge() {
  if (next_edge_) {
    world_.scheduler().cancel(*next_edge_);
    next_edge_.reset();
  }
  const double revs = static_cast<double>(blade_passages_ + 1) / options_.blades;
  const auto when = model_.time_of_revolutions(revs);
  if (!when) {
    return;
  }
  next_edge_ = world_.scheduler().schedule_at(*when, [this] { edge(); });
}

void MockEsc::edge() {
  next_edge_.reset();
  ++blade_passages_;
  sim::SimLine& line = world_.line(*options_.tacho_line);
  const SimTime now = world_.now();
  const SimTime rise =
      std::max(now + from_seconds(std::abs(rng_.normal(0.0, to_seconds(params_.tacho_jitter)))), last_line_change_);
  // The photodiode's pulse: the rise is what the capture input stamps.
  world_.scheduler().schedule_at(rise, [this, &line, rise] {
    line.set(rise, 1.0);
    last_line_change_ = rise;
  });
  world_.scheduler().schedule_at(rise + kPulseWidth, [this, &line, rise] {
    line.set(rise + kPulseWidth, 0.0);
    last_line_change_ = rise + kPulseWidth;
  });
  schedule_next_edge();
}

}  // namespace timerig::can::mock
