# Reports read records (JSON) and render them: HTML pages with inline SVG plots, CSV of every plotted
# series, an index linking several pages; and latency budgets composed from stage distributions.
add_library(timerig_reports STATIC
  budget.cpp
  budget_db.cpp
  budget_file.cpp
  csv_export.cpp
  fleet_page.cpp
  grid_distribution.cpp
  html.cpp
  index_page.cpp
  quantile_distribution.cpp
  record_report.cpp
  svg_plot.cpp
)
target_link_libraries(timerig_reports PUBLIC timerig_core timerig_calibration)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_reports)
