#pragma once
// The checks a record passes before the store accepts it: the parts of
// fixtures/schema/record.schema.json the database relies on (identity, provenance, the
// calibration values), each failure naming the JSON path, the value found and what was expected.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/store.hpp"

namespace timerig::calibration {

/// A record's fields the store keeps in columns, beside the full JSON.
struct CheckedRecord {
  RecordProvenance provenance;
  std::string bench_file;
  std::string subject_kind;
  std::string subject_model;
  std::string subject_unit;
  bool partial = false;
  std::vector<CalibrationValue> values;
};

/// Throws BadInput ("record.json: results/calibration/2/value: got "fast", expected a number").
/// `source` names the record in messages (a file name, or the record id).
CheckedRecord check_record(const nlohmann::json& record, const std::string& source);

}  // namespace timerig::calibration
