# `timerig pps`: PPS characterization, rig oscillator against GPS, and the sync truth check.
add_library(timerig_pps_procedure STATIC
  correlated_mean.cpp
  pps_procedure.cpp
  pulse_train.cpp
  sync_truth_check.cpp
)
target_link_libraries(timerig_pps_procedure PUBLIC timerig_procedures timerig_pps timerig_gpio timerig_rig_sync timerig_rig_host)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_pps_procedure)
