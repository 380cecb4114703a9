# Message pipelines: what `pipeline-latency` histograms and `monitor` watches. The capability: the
# MessagePipeline interface (timerig_pipeline). Backends: the simulated pipeline of a simulated
# bench (mock/) and the bench camera's frames on a real one (camera/); the session opens the one
# its bench has.
add_library(timerig_pipeline INTERFACE)
target_link_libraries(timerig_pipeline INTERFACE timerig_core)

add_library(timerig_pipeline_mock STATIC mock/mock_pipeline_config.cpp mock/mock_latency_pipeline.cpp)
target_link_libraries(timerig_pipeline_mock PUBLIC timerig_pipeline)

add_library(timerig_pipeline_camera STATIC camera/camera_pipeline.cpp)
target_link_libraries(timerig_pipeline_camera PUBLIC timerig_pipeline timerig_camera)
