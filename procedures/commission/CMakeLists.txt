# Actuator commissioning: step plans, the first-order-plus-dead-time fit, the procedure.
timerig_add_procedure(timerig_commission
  SOURCES fopdt_fit.cpp step_chain_model.cpp telemetry_delay.cpp rpm_series.cpp step_plan.cpp commission.cpp
          unit_history.cpp
  LINKS timerig_conditions timerig_can timerig_edges timerig_calibration timerig_rig_host Eigen3::Eigen spdlog::spdlog)
