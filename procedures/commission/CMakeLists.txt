# Actuator commissioning: step plans, the first-order-plus-dead-time fit, the procedure.
add_library(timerig_commission STATIC
  fopdt_fit.cpp
  rpm_series.cpp
  step_plan.cpp
  commission.cpp
  unit_history.cpp
)
target_link_libraries(timerig_commission PUBLIC timerig_procedures timerig_can timerig_edges timerig_calibration timerig_rig_host Eigen3::Eigen spdlog::spdlog)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_commission)
