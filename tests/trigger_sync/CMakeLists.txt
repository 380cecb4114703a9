timerig_add_test_suite(trigger_sync_tests
  SOURCES
    test_frame_matching.cpp
    test_trigger_sync_aravis.cpp
    test_trigger_sync_procedure.cpp
  LIBS timerig_trigger_sync PkgConfig::ARAVIS
  LABELS trigger_sync)
