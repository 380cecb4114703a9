# Live adapters over a bench's devices for monitor: the rig's clock sync as a sync probe. (The bench
# camera's frames as per-frame latencies are a message pipeline: drivers/pipeline/camera.)
timerig_add_procedure(timerig_live_adapters SOURCES rig_sync_probe.cpp
                      LINKS timerig_monitor timerig_rig_host timerig_rig_sync)
