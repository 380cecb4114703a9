# Live health of a running bench: per-adapter sliding-window latency, publisher staleness, sync
# residuals, the watchdog alarms raised from them, and the procedure behind `timerig monitor`.
timerig_add_procedure(timerig_monitor SOURCES health_monitor.cpp LINKS timerig_conditions)

# The same health as Prometheus metrics, served over HTTP while the monitor runs.
add_library(timerig_monitor_metrics STATIC metrics_exporter.cpp metrics_server.cpp clock_sync_metrics.cpp)
target_link_libraries(timerig_monitor_metrics PUBLIC timerig_monitor timerig_rig_host PRIVATE PkgConfig::HTTPLIB)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_monitor_metrics)

timerig_add_procedure(timerig_monitor_procedure SOURCES monitor_procedure.cpp
                      LINKS timerig_monitor timerig_monitor_metrics timerig_live_adapters timerig_pipeline timerig_rig_host
                            timerig_rig_sync)
