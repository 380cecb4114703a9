#pragma once
// ESC telemetry arrives a constant delay after the ESC sampled the speed, and from telemetry alone
// that delay cannot be told from the motor's dead time. It is known in two ways: declared in the
// motor's airframe entry (`telemetry_delay_ms`, `telemetry_delay_sigma_ms`), or measured by an
// earlier commissioning with the optical tachometer (telemetry dead time minus the tachometer's)
// and kept in the calibration store under the ESC model (the motor's `esc_model`). A
// telemetry-only fit subtracts it; without it, the dead time is command -> telemetry.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/store.hpp"
#include "core/config/airframe.hpp"
#include "procedures/commission/fopdt_fit.hpp"

namespace timerig::procedures::commission {

inline constexpr const char* kTelemetryDelayQuantity = "telemetry_delay_ms";

struct KnownTelemetryDelay {
  Estimate delay;         ///< seconds
  std::string source;     ///< "airframe" or "calibration_store"
  std::string record_id;  ///< the store's record it came from
  std::string esc_model;
};

/// The motor's declared delay, else the store's latest for its ESC model (when it names one and a
/// store is given), else nothing.
std::optional<KnownTelemetryDelay> known_telemetry_delay(const config::MotorConfig& motor, calibration::Store* store);

/// The motor's dead time from a telemetry fit's, less the known delay: the value and its 95 %
/// interval shift by the delay, whose uncertainty adds in quadrature to each side.
Estimate motor_dead_time(const Estimate& telemetry_dead_time, const Estimate& delay);

/// One ESC model's delay from each motor's measurement: the inverse-variance weighted mean, its
/// sigma scaled up when the motors disagree more than their sigmas say (Birge ratio).
Estimate combine_delays(const std::vector<Estimate>& per_motor);

/// `results.motors[].telemetry_delay`: what was subtracted and where it came from.
nlohmann::json telemetry_delay_json(const KnownTelemetryDelay& known);

}  // namespace timerig::procedures::commission
