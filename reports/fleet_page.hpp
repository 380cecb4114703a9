#pragma once
// The fleet page (`timerig db report`): every unit and sensor model of a calibration store on one
// self-contained HTML page — latest values with their 95 % intervals, which bench and rig measured
// them, the units `db drift` flags — and a page per unit with its history plotted across
// commissionings, both linking each value to its record's own report, written beside them.
//
//   DIR/index.html            the fleet
//   DIR/units/<key>.html      one unit or sensor model
//   DIR/records/<stem>.html   each record's report (and its .csv), as `timerig report` writes it

#include <string>
#include <vector>

#include "calibration/store.hpp"

namespace timerig::reports {

struct FleetReportFiles {
  std::string index;
  std::vector<std::string> unit_pages;
  std::vector<std::string> record_pages;
};

/// Writes the fleet page, the unit pages and the record reports of `store` into `dir`.
FleetReportFiles write_fleet_report(calibration::Store& store, const std::string& dir, const std::string& title,
                                    const calibration::DriftTolerance& tolerance);

}  // namespace timerig::reports
