#pragma once
// Draws one plot of a record's `raw.plots` (schema $defs/plot) as inline SVG, knowing nothing about
// the procedure that made it: histograms with percentile markers, lines with uncertainty bands,
// scatter plots and timing diagrams. A new procedure gets its plots by filling that contract.

#include <string>

#include <nlohmann/json_fwd.hpp>

namespace timerig::reports {

struct SvgSize {
  int width = 1000;
  int height = 380;
};

/// The SVG element (with id "plot-<id>") for one plot view. Malformed views raise BadInput naming
/// the plot and the key.
std::string render_plot_svg(const nlohmann::json& plot, SvgSize size = {});

/// Checks a plot view against the contract (id, title, kind, series with equal-length x/y/lower/upper).
void check_plot(const nlohmann::json& plot, const std::string& where);

}  // namespace timerig::reports
