#include "core/record/calibration_value.hpp"

namespace timerig::record {

using nlohmann::json;

json CalibrationValue::to_json() const {
  json j = {{"kind", kind}, {"key", key}};
  if (!model.empty()) {
    j["model"] = model;
  }
  if (!airframe.empty()) {
    j["airframe"] = airframe;
  }
  if (!position.empty()) {
    j["position"] = position;
  }
  if (esc_node_id) {
    j["esc_node_id"] = *esc_node_id;
  }
  j["quantity"] = quantity;
  j["value"] = value;
  j["unit"] = unit;
  if (uncertainty) {
    j["uncertainty"] = *uncertainty;
  }
  if (ci95_low) {
    j["ci95_low"] = *ci95_low;
  }
  if (ci95_high) {
    j["ci95_high"] = *ci95_high;
  }
  return j;
}

}  // namespace timerig::record
