# The pipeline-latency procedure: the end-to-end latency of a sensor pipeline (the mock one on a
# simulated bench, the bench camera's frames on a real one) under any test condition.
add_library(timerig_pipeline_latency STATIC pipeline_latency.cpp)
target_link_libraries(timerig_pipeline_latency PUBLIC timerig_conditions PRIVATE timerig_live_adapters)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_pipeline_latency)
