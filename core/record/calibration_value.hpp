#pragma once
// One value of a record's `results.calibration` (schema $defs/calibration_value), in the form the
// calibration DB stores it; procedures fill it instead of typing its JSON out, and the store reads
// it back from a record's JSON.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace timerig::record {

/// One value for the calibration DB: per sensor model, per actuator unit, or per rig unit.
struct CalibrationValue {
  std::string kind;  ///< sensor_model | actuator_unit | rig_unit
  std::string key;   ///< model name (sensor_model) or unit serial (actuator_unit, rig_unit)
  std::string model;
  std::string airframe;
  std::string position;
  std::optional<std::int64_t> esc_node_id;
  std::string quantity;  ///< e.g. tau_up_ms
  double value = 0.0;
  std::string unit;
  std::optional<double> uncertainty;  ///< one sigma, in `unit`
  std::optional<double> ci95_low;
  std::optional<double> ci95_high;

  [[nodiscard]] nlohmann::json to_json() const;
};

}  // namespace timerig::record
