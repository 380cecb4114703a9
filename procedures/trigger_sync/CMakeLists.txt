# `timerig trigger-sync`: camera hardware trigger from the rig, frame matching, camera clock fit,
# trigger -> exposure delay.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
add_library(timerig_trigger_sync STATIC
  aravis_acquisition.cpp
  aravis_triggered_stream.cpp
  camera_clock_fit.cpp
  frame_matching.cpp
  sim_triggered_camera.cpp
  trigger_line.cpp
  trigger_delay.cpp
  trigger_sync_procedure.cpp
)
target_link_libraries(timerig_trigger_sync PUBLIC timerig_procedures timerig_rig_host timerig_camera PRIVATE timerig_gpio Eigen3::Eigen PkgConfig::ARAVIS)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_trigger_sync)
