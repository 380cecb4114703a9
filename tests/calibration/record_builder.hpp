#pragma once
// Records for the store tests, built with record::Record as a procedure would: a motor
// commissioning of an airframe (per-unit tau_up/tau_down) and a camera characterization (per model).

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/record/record.hpp"

namespace timerig::test {

struct MotorTruth {
  std::string serial;
  std::string position;
  int esc_node_id = 0;
  double tau_up_ms = 0.0;
  double tau_down_ms = 0.0;
};

/// The four units of fixtures/airframes/quad-mock.yaml with their true time constants.
inline std::vector<MotorTruth> quad_mock_motors() {
  return {{"MOT-A1001", "front_right", 11, 32, 55},
          {"MOT-A1002", "rear_left", 12, 35, 60},
          {"MOT-A1003", "front_left", 13, 30, 52},
          {"MOT-A1004", "rear_right", 14, 41, 70}};
}

inline record::Record base_record(const std::string& procedure, const std::string& started_utc) {
  record::Provenance p;
  p.bench_name = "mock-bench";
  p.bench_file = "fixtures/benches/mock.yaml";
  p.software_version = "0.1.0-test";
  p.rig_serial = "SIM-RIG-0001";
  p.rig_firmware = "0.1.0";
  p.backends = {{"rig", "sim"}, {"can", "mock"}};
  p.seed = 7;
  p.simulated = true;
  record::Record r(procedure, "1.0", p);
  r.set_times(started_utc, started_utc);
  return r;
}

inline nlohmann::json motor_record(const std::string& started_utc, const std::vector<MotorTruth>& motors,
                                   const std::string& airframe = "quad-mock-0001") {
  record::Record r = base_record("motor_step", started_utc);
  r.subject() = {"airframe", "quad-x-5in", airframe};
  auto values = nlohmann::json::array();
  for (const auto& m : motors) {
    for (const auto& [quantity, value] :
         {std::pair{"tau_up_ms", m.tau_up_ms}, std::pair{"tau_down_ms", m.tau_down_ms}}) {
      values.push_back({{"kind", "actuator_unit"},
                        {"key", m.serial},
                        {"model", "mot-2207-1750kv"},
                        {"airframe", airframe},
                        {"position", m.position},
                        {"esc_node_id", m.esc_node_id},
                        {"quantity", quantity},
                        {"value", value},
                        {"unit", "ms"},
                        {"uncertainty", 0.4},
                        {"ci95_low", value - 0.8},
                        {"ci95_high", value + 0.8}});
    }
  }
  r.results()["calibration"] = values;
  return r.to_json();
}

inline nlohmann::json camera_record(const std::string& started_utc, const std::string& model,
                                    double stamp_to_measure_us, double latency_p99_us) {
  record::Record r = base_record("led_latency", started_utc);
  r.subject() = {"camera_model", model, "CAM-0001"};
  r.results()["calibration"] = nlohmann::json::array({{{"kind", "sensor_model"},
                                                       {"key", model},
                                                       {"quantity", "stamp_to_measure_us"},
                                                       {"value", stamp_to_measure_us},
                                                       {"unit", "us"},
                                                       {"uncertainty", 20.0}},
                                                      {{"kind", "sensor_model"},
                                                       {"key", model},
                                                       {"quantity", "latency_p99_us"},
                                                       {"value", latency_p99_us},
                                                       {"unit", "us"},
                                                       {"uncertainty", 150.0}}});
  return r.to_json();
}

/// The record with `n` raw samples in a plot, as a commissioning carries them: x a time axis that
/// advances by a jittered period, y a normalized response with noise, every double with all its
/// digits. Seeded, so the same record comes back on every run (bar its fresh record id).
inline nlohmann::json with_raw_samples(nlohmann::json record, std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 3e-4);
  std::uniform_real_distribution<double> period(0.9, 1.1);
  auto x = nlohmann::json::array();
  auto y = nlohmann::json::array();
  double t = -20.0;
  for (std::size_t i = 0; i < n; ++i) {
    t += period(rng);
    x.push_back(t);
    y.push_back((t > 0 ? 1.0 - std::exp(-t / 35.0) : 0.0) + noise(rng));
  }
  record["raw"]["plots"].push_back({{"id", "step"},
                                    {"title", "normalized step"},
                                    {"kind", "line"},
                                    {"x_label", "ms"},
                                    {"y_label", "fraction"},
                                    {"series", nlohmann::json::array({{{"label", "samples"}, {"x", x}, {"y", y}}})}});
  return record;
}

}  // namespace timerig::test
