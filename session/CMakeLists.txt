# The session every procedure runs in: it checks every device section through its capability's
# registry when it starts and opens each device once. It links the capability interfaces for the
# procedures above it, and every backend list (privately) to open what the bench names.
add_library(timerig_session STATIC
  session.cpp
)
target_link_libraries(timerig_session
  PUBLIC timerig_core timerig_camera timerig_pulse_output timerig_edges timerig_can timerig_rig_host timerig_rig_sync
         timerig_pipeline
  PRIVATE timerig_camera_backends timerig_pulse_output_backends timerig_edge_input_backends timerig_can_backends
          timerig_rig_links timerig_edges_mock
          timerig_pipeline_mock timerig_pipeline_camera)
# The name this library had before the session left procedures/ (kept for suites that link it).
add_library(timerig_procedures ALIAS timerig_session)
