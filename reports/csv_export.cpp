#include "reports/csv_export.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace timerig::reports {

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) {
    return text;
  }
  std::string out = "\"";
  for (const char c : text) {
    out += c;
    if (c == '"') {
      out += '"';
    }
  }
  return out + "\"";
}

std::string plots_csv(const nlohmann::json& plots) {
  std::string out = "plot_id,series,index,x,y,lower,upper\n";
  if (!plots.is_array()) {
    return out;
  }
  for (const auto& plot : plots) {
    const std::string id = csv_field(plot.value("id", std::string{}));
    for (const auto& s : plot.value("series", nlohmann::json::array())) {
      const std::string label = csv_field(s.value("label", std::string{}));
      const auto& x = s.at("x");
      const auto& y = s.at("y");
      const bool has_band = s.contains("lower") && s.contains("upper");
      for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
        // Full precision: the CSV is the data, the SVG only its picture.
        out += fmt::format("{},{},{},{},{}", id, label, i, x[i].get<double>(), y[i].get<double>());
        if (has_band && i < s.at("lower").size() && i < s.at("upper").size()) {
          out += fmt::format(",{},{}\n", s.at("lower")[i].get<double>(), s.at("upper")[i].get<double>());
        } else {
          out += ",,\n";
        }
      }
    }
  }
  return out;
}

}  // namespace timerig::reports
