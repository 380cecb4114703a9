timerig_add_test_suite(trigger_sync_tests
  SOURCES
    test_frame_matching.cpp
    test_trigger_sync_procedure.cpp
  LIBS timerig_trigger_sync
  LABELS trigger_sync)
# Against Aravis' fake cameras: one fake GigE Vision camera may serve per network namespace, so
# these hold the lock the camera tests take too.
timerig_add_test_suite(trigger_sync_aravis_tests
  SOURCES test_trigger_sync_aravis.cpp
  LIBS timerig_trigger_sync PkgConfig::ARAVIS
  LABELS trigger_sync aravis
  PROPERTIES RESOURCE_LOCK aravis_gv_fake)
