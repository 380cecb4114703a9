#pragma once
// Units that moved since their last commissioning: each new per-unit value against the latest one
// the calibration store holds for the same unit and quantity, with the store's own drift tolerance
// (the one `timerig db drift` applies), so that what this procedure reports and what the store
// flags agree.

#include <nlohmann/json.hpp>

#include "calibration/store.hpp"

namespace timerig::procedures::commission {

/// `calibration` is the record's results.calibration array. Returns one entry per moved value:
/// {key, position, quantity, value, previous, relative, previous_record_id}.
nlohmann::json moved_since_last(calibration::Store& store, const nlohmann::json& calibration,
                                const calibration::DriftTolerance& tolerance = {});

}  // namespace timerig::procedures::commission
