# Live health of a running bench: per-adapter sliding-window latency, publisher staleness, sync
# residuals, the watchdog alarms raised from them, and the procedure behind `timerig monitor`.
add_library(timerig_monitor STATIC health_monitor.cpp)
target_link_libraries(timerig_monitor PUBLIC timerig_conditions)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_monitor)

add_library(timerig_monitor_procedure STATIC monitor_procedure.cpp)
target_link_libraries(timerig_monitor_procedure PUBLIC timerig_monitor timerig_live_adapters timerig_rig_host
                                                       timerig_rig_sync)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_monitor_procedure)
