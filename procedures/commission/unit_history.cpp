#include "procedures/commission/unit_history.hpp"

#include <cmath>
#include <map>

#include "core/errors.hpp"

namespace timerig::procedures::commission {

nlohmann::json moved_since_last(calibration::Store& store, const nlohmann::json& calibration,
                                const calibration::DriftTolerance& tolerance) {
  nlohmann::json moved = nlohmann::json::array();
  std::map<std::string, std::optional<calibration::UnitCalibration>> known;
  for (const auto& v : calibration) {
    const std::string key = v.at("key");
    auto it = known.find(key);
    if (it == known.end()) {
      std::optional<calibration::UnitCalibration> latest;
      try {
        latest = store.show(key);
      } catch (const BadInput&) {
        // first commissioning of this unit
      }
      it = known.emplace(key, std::move(latest)).first;
    }
    if (!it->second) {
      continue;
    }
    for (const auto& prev : it->second->latest) {
      if (prev.value.quantity != v.at("quantity").get<std::string>() || prev.value.value == 0.0) {
        continue;
      }
      const double value = v.at("value");
      const double relative = (value - prev.value.value) / std::abs(prev.value.value);
      if (std::abs(relative) > tolerance.relative) {
        moved.push_back({{"key", key},
                         {"position", v.value("position", "")},
                         {"quantity", prev.value.quantity},
                         {"value", value},
                         {"previous", prev.value.value},
                         {"relative", relative},
                         {"previous_record_id", prev.provenance.record_id}});
      }
    }
  }
  return moved;
}

}  // namespace timerig::procedures::commission
