# Live adapters over a bench's devices for monitor and pipeline-latency: the rig's clock sync as a
# sync probe, the bench camera's frames as per-frame latencies.
timerig_add_procedure(timerig_live_adapters SOURCES camera_latency_feed.cpp rig_sync_probe.cpp
                      LINKS timerig_monitor timerig_rig_host timerig_rig_sync timerig_camera)
