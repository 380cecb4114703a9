#pragma once
// Every plotted series of a record as one long CSV table, so any plot can be re-made elsewhere:
//   plot_id,series,index,x,y,lower,upper

#include <string>

#include <nlohmann/json_fwd.hpp>

namespace timerig::reports {

std::string plots_csv(const nlohmann::json& plots);
/// One CSV field, quoted when it holds a comma, quote or newline (RFC 4180).
std::string csv_field(const std::string& text);

}  // namespace timerig::reports
