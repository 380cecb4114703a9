#pragma once
// The project's PX4-shaped test models (fixtures/models) and the store values the SDF tests patch
// them with: the quad-mock airframe's four units, whose true time constants are known.

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "calibration/store.hpp"
#include "tests/calibration/record_builder.hpp"
#include "tests/calibration/store_fixture.hpp"
#include "tests/support/paths.hpp"

namespace timerig::test {

inline const char* kX500Model = "fixtures/models/timerig_quad_x500/model.sdf";
inline const char* kIrisModel = "fixtures/models/timerig_quad_iris/timerig_quad_iris.sdf";

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The values of one commissioning of `motors` on airframe quad-mock-0001.
inline std::vector<calibration::StoredValue> commissioned(TestStore& t, const std::vector<MotorTruth>& motors) {
  auto store = calibration::open_store(t.url());
  store->import_record(motor_record("2026-01-10T09:00:00.000Z", motors));
  return store->all_values();
}

/// The PX4 quad-x motor number of each quad-mock position.
inline int motor_number(const std::string& position) {
  return position == "front_right" ? 0 : position == "rear_left" ? 1 : position == "front_left" ? 2 : 3;
}

}  // namespace timerig::test
