#include "procedures/commission/telemetry_delay.hpp"

#include <cmath>

namespace timerig::procedures::commission {

namespace {
constexpr double kZ95 = 1.959963984540054;
}

std::optional<KnownTelemetryDelay> known_telemetry_delay(const config::MotorConfig& motor, calibration::Store* store) {
  if (motor.telemetry_delay) {
    return KnownTelemetryDelay{{motor.telemetry_delay->ms * 1e-3, motor.telemetry_delay->sigma_ms * 1e-3, {}, {}},
                               "airframe",
                               "",
                               motor.esc_model};
  }
  if (store == nullptr || motor.esc_model.empty()) {
    return std::nullopt;
  }
  const auto stored = store->latest_value("sensor_model", motor.esc_model, kTelemetryDelayQuantity);
  if (!stored) {
    return std::nullopt;
  }
  return KnownTelemetryDelay{{stored->value.value * 1e-3, stored->value.uncertainty.value_or(0.0) * 1e-3, {}, {}},
                             "calibration_store",
                             stored->provenance.record_id,
                             motor.esc_model};
}

Estimate motor_dead_time(const Estimate& telemetry_dead_time, const Estimate& delay) {
  const double value = telemetry_dead_time.value - delay.value;
  const double spread = kZ95 * delay.sigma;
  const double low = value - std::hypot(telemetry_dead_time.value - telemetry_dead_time.ci95_low(), spread);
  const double high = value + std::hypot(telemetry_dead_time.ci95_high() - telemetry_dead_time.value, spread);
  return {value, (high - low) / (2 * kZ95), low, high};
}

Estimate combine_delays(const std::vector<Estimate>& per_motor) {
  double sw = 0;
  double swx = 0;
  for (const auto& e : per_motor) {
    const double w = 1.0 / std::max(e.sigma * e.sigma, 1e-18);
    sw += w;
    swx += w * e.value;
  }
  Estimate out;
  if (sw <= 0) {
    return out;
  }
  out.value = swx / sw;
  out.sigma = std::sqrt(1.0 / sw);
  if (per_motor.size() > 1) {
    double chi2 = 0;
    for (const auto& e : per_motor) {
      chi2 += (e.value - out.value) * (e.value - out.value) / std::max(e.sigma * e.sigma, 1e-18);
    }
    out.sigma *= std::max(1.0, std::sqrt(chi2 / static_cast<double>(per_motor.size() - 1)));
  }
  return out;
}

nlohmann::json telemetry_delay_json(const KnownTelemetryDelay& known) {
  nlohmann::json j = {
      {"value_ms", known.delay.value * 1e3}, {"uncertainty_ms", known.delay.sigma * 1e3}, {"source", known.source}};
  if (!known.esc_model.empty()) {
    j["esc_model"] = known.esc_model;
  }
  if (!known.record_id.empty()) {
    j["record_id"] = known.record_id;
  }
  return j;
}

}  // namespace timerig::procedures::commission
