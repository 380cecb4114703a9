# `timerig trigger-sync`: the camera triggered at known times (any backend with a trigger input),
# frame matching, camera clock fit, trigger -> exposure delay, in its steps (acquire:
# camera_acquisition.cpp, analyse, record; run() in trigger_sync_procedure.cpp takes them in order).
find_package(Eigen3 REQUIRED NO_MODULE)
timerig_add_procedure(timerig_trigger_sync
  SOURCES trigger_sync_procedure.cpp camera_acquisition.cpp analyse.cpp record.cpp camera_clock_fit.cpp
          frame_matching.cpp trigger_line.cpp trigger_delay.cpp
  LINKS timerig_conditions timerig_camera timerig_pulse_output timerig_rig_host Eigen3::Eigen)
