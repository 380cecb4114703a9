# The pipeline-latency procedure: the end-to-end latency of a (mock) sensor pipeline under any
# test condition; the procedure the conditions pieces are exercised on.
add_library(timerig_pipeline_latency STATIC pipeline_latency.cpp)
target_link_libraries(timerig_pipeline_latency PUBLIC timerig_conditions)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_pipeline_latency)
