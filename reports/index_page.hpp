#pragma once
// The page that links several record reports: one row per record with its outcome and headline
// measurements, plus history plots of calibration values that recur across the records.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace timerig::reports {

struct IndexEntry {
  nlohmann::json record;
  std::string href;  ///< the record's page, relative to the index
};

std::string render_index_html(const std::string& title, const std::vector<IndexEntry>& entries,
                              const nlohmann::json& extra_plots = nlohmann::json::array(),
                              const std::string& footer_html = "");

}  // namespace timerig::reports
