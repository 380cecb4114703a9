# Live health of a running bench: per-adapter sliding-window latency, publisher staleness, sync
# residuals, and the watchdog alarms raised from them.
add_library(timerig_monitor STATIC health_monitor.cpp)
target_link_libraries(timerig_monitor PUBLIC timerig_conditions)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_monitor)

# The same health as Prometheus metrics, served over HTTP while the monitor runs.
add_library(timerig_monitor_metrics STATIC metrics_exporter.cpp metrics_server.cpp clock_sync_metrics.cpp)
target_link_libraries(timerig_monitor_metrics PUBLIC timerig_monitor timerig_rig_host PRIVATE PkgConfig::HTTPLIB)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_monitor_metrics)
