#pragma once
// A simulator model patched in place: the motor plugins of an SDF model (Gazebo Classic
// libgazebo_motor_model.so or gz-sim MulticopterMotorModel, as PX4's multicopter models use them)
// get the timeConstantUp/timeConstantDown of the unit commissioned at their motor, and nothing
// else in the file changes: comments, order and indentation stay (tinyxml2 keeps the comments and
// order; the printer writes the indentation the file used).

#include <string>
#include <vector>

#include "calibration/exports.hpp"

namespace timerig::calibration {

struct SdfPatch {
  std::string text;  ///< the patched model
  /// One line per motor plugin: what it got from which unit and record, or why it kept its values.
  std::vector<std::string> changes;
};

/// Patches `model_text` (read from `model_file`, which messages name with the line) for
/// `airframe`. A plugin's motor is its <motorNumber> (gz-sim also <actuator_number>), else the N of
/// a <jointName> rotor_N_joint. BadInput when the file is not XML, has no motor plugin of the
/// flavor, a plugin has no motor number, two plugins share one, or — unless `allow_partial` — a
/// motor has no commissioned unit or a unit has no motor in the model.
SdfPatch patch_sdf_model(const std::string& model_text, const std::string& model_file,
                         const std::vector<StoredValue>& values, const std::string& airframe, SdfFlavor flavor,
                         bool allow_partial);

}  // namespace timerig::calibration
