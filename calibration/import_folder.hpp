#pragma once
// Stores every record of a session's output folder that the store does not hold yet: the last step
// of a bench session (`timerig demo`) and `timerig db import DIR`.

#include <cstddef>
#include <string>

#include "calibration/store.hpp"

namespace timerig::calibration {

struct FolderImport {
  std::size_t imported = 0;        ///< records stored now
  std::size_t already_stored = 0;  ///< records the store held before (e.g. imported by their procedure)
  std::size_t values = 0;          ///< calibration values stored now
};

/// Imports the record files (*.json with a record_id) in `dir`, in file-name order, each in its own
/// transaction. Other JSON files are left alone; a record that fails the checks throws BadInput
/// naming its file (the records before it stay stored).
FolderImport import_folder(Store& store, const std::string& dir);

}  // namespace timerig::calibration
