# Aravis against its own fake cameras. Only one fake GigE camera may serve per network namespace,
# so these entries hold a lock that other Aravis tests take too.
timerig_add_test_suite(aravis_tests
  SOURCES test_aravis_camera.cpp
  LIBS timerig_camera PkgConfig::ARAVIS
  LABELS camera aravis
  PROPERTIES RESOURCE_LOCK aravis_gv_fake)
