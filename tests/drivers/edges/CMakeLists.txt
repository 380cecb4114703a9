timerig_add_test_suite(edges_tests
  SOURCES test_rfc2783.cpp
  LIBS timerig_pps_procedure
  LABELS pps)
