#pragma once
// What the fleet takes out of the store: simulator motor models per airframe (Gazebo Classic
// gazebo_motor_model and gz-sim MulticopterMotorModel plugin blocks with per-rotor
// timeConstantUp/timeConstantDown), a Kalibr-style camera timing YAML per sensor model, and
// everything as JSON or CSV. PX4 firmware has no motor time-constant parameter, so motor constants
// leave only as simulator SDF.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/store.hpp"

namespace timerig::calibration {

enum class SdfFlavor {
  gazebo_classic,  ///< libgazebo_motor_model.so, as in PX4's gazebo-classic iris model
  gz_sim,          ///< gz::sim::systems::MulticopterMotorModel, as in PX4's gz x500 model
};

/// A commissioned unit on one of an airframe's rotors, numbered like PX4's quad-x SITL models, with
/// its latest time constants.
struct RotorUnit {
  int motor_number = 0;
  std::string serial;
  std::string position;
  std::string direction;  ///< cw | ccw
  double tau_up_s = 0;
  double tau_down_s = 0;
  std::string up_record_id;
  std::string down_record_id;
};

/// The airframe's units by motor number. BadInput when the airframe is unknown, a unit lacks a
/// time constant, or a position has no PX4 quad-x rotor.
std::map<int, RotorUnit> airframe_rotor_units(const std::vector<StoredValue>& values, const std::string& airframe);

/// The plugin blocks of one airframe's rotors, ready to paste into (or include from) the PX4 SITL
/// model in place of its motor plugins. Each unit's latest tau_up / tau_down become the rotor's
/// timeConstantUp / timeConstantDown in seconds; the elements timerig does not measure keep the PX4
/// model's values. BadInput when the airframe is unknown, a rotor lacks a time constant, or a
/// position has no PX4 quad-x rotor.
std::string export_sdf(const std::vector<StoredValue>& values, const std::string& airframe, SdfFlavor flavor);

/// Kalibr-style camchain timing: one camN block per sensor model with `timeshift_cam_imu` (seconds,
/// t_imu = t_cam + shift) from its stamp-to-measure offset, plus every other timing quantity of the
/// model under `timerig:`. BadInput when no sensor model is stored.
std::string export_kalibr(const std::vector<StoredValue>& values);

/// One row per stored value with its provenance (RFC 4180 quoting).
std::string export_csv(const std::vector<StoredValue>& values);

/// Everything: the values with provenance and the full records.
nlohmann::json export_json(const std::vector<StoredValue>& values, const std::vector<nlohmann::json>& records,
                           int schema_version);

/// Seconds from a value in s, ms, us or ns; BadInput for any other unit.
double to_seconds(double value, const std::string& unit, const std::string& what);

}  // namespace timerig::calibration
