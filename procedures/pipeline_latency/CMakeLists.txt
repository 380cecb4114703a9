# The pipeline-latency procedure: the end-to-end latency of a sensor pipeline (the mock one on a
# simulated bench, the bench camera's frames on a real one) under any test condition.
timerig_add_procedure(timerig_pipeline_latency SOURCES pipeline_latency.cpp
                      LINKS timerig_conditions timerig_pipeline)
