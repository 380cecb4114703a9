# Live health of a running bench: per-adapter sliding-window latency, publisher staleness, sync
# residuals, the watchdog alarms raised from them, and the procedure behind `timerig monitor`.
timerig_add_procedure(timerig_monitor SOURCES health_monitor.cpp LINKS timerig_conditions)
timerig_add_procedure(timerig_monitor_procedure SOURCES monitor_procedure.cpp
                      LINKS timerig_monitor timerig_live_adapters timerig_rig_host timerig_rig_sync)
