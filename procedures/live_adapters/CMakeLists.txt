# Live adapters over a bench's devices for monitor and pipeline-latency: the rig's clock sync as a
# sync probe, the bench camera's frames as per-frame latencies.
add_library(timerig_live_adapters STATIC camera_latency_feed.cpp rig_sync_probe.cpp)
target_link_libraries(timerig_live_adapters PUBLIC timerig_monitor timerig_rig_host timerig_rig_sync timerig_camera)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_live_adapters)
