# End-to-end clock sync on the sim rig, and the `timerig sync` CLI (needs the timerig binary).
timerig_add_test_suite(rig_sync_e2e_tests
  SOURCES test_sync_e2e.cpp
  LIBS timerig_proc_clock_sync
  LABELS rig)
add_dependencies(rig_sync_e2e_tests timerig)
