timerig_add_test_suite(rig_sim_tests
  SOURCES test_sim_rig.cpp
  LIBS timerig_rig_host
  LABELS rig)
