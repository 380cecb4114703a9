#pragma once
// An airframe file describes one vehicle to commission: its identity, safety limits, and each motor
// (position, ESC node id, unit serial) with an optional `mock:` block of ground truth.
//
//   airframe: quad-x-0042
//   model: quad-x
//   limits: {throttle_min: 0.05, throttle_max: 0.6, max_current_a: 40}
//   motors:
//     - {position: front_right, esc_node_id: 1, serial: M-1001, blades: 2, esc_model: blheli32-45a,
//        telemetry_delay_ms: 2, telemetry_delay_sigma_ms: 0.2, mock: {tau_up_ms: 30, ...}}
//   tacho: {first_channel: 4}      # motor k's photodiode on rig input 4 + k

#include <optional>
#include <string>
#include <vector>

#include "core/config/config_node.hpp"

namespace timerig::config {

/// The delay of an ESC's telemetry (from its sample to its message on the bus), as declared.
struct TelemetryDelay {
  double ms = 0;
  double sigma_ms = 0;  ///< one sigma; default half the delay
};

struct MotorConfig {
  std::string position;
  int esc_index = 0;    ///< index in the RawCommand array (0-based)
  int esc_node_id = 0;  ///< DroneCAN node id of the ESC
  std::string serial;   ///< the unit serial the calibration DB keys on
  int blades = 2;       ///< propeller blades: tachometer edges per revolution
  /// The ESC's model (`esc_model`): the calibration store keeps its telemetry delay per model.
  std::string esc_model;
  /// `telemetry_delay_ms` (and `telemetry_delay_sigma_ms`), when the motor entry declares it.
  std::optional<TelemetryDelay> telemetry_delay;
  std::optional<ConfigNode> mock;
  ConfigNode node;
};

struct AirframeLimits {
  double throttle_min = 0.05;
  double throttle_max = 0.6;
  double max_current_a = 60.0;
  double telemetry_timeout_ms = 100.0;
};

class Airframe {
 public:
  static Airframe load(const std::string& path);
  static Airframe parse(const ConfigNode& root);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const std::string& model() const { return model_; }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const AirframeLimits& limits() const { return limits_; }
  [[nodiscard]] const std::vector<MotorConfig>& motors() const { return motors_; }
  /// `tacho: {first_channel: N}`: motor k's photodiode is on rig input N + k (none: no tachometer).
  [[nodiscard]] std::optional<int> tacho_first_channel() const { return tacho_first_channel_; }
  [[nodiscard]] const ConfigNode& root() const { return root_; }

 private:
  explicit Airframe(ConfigNode root) : root_(std::move(root)) {}
  ConfigNode root_;
  std::string name_;
  std::string model_;
  std::string file_;
  AirframeLimits limits_;
  std::vector<MotorConfig> motors_;
  std::optional<int> tacho_first_channel_;
};

}  // namespace timerig::config
