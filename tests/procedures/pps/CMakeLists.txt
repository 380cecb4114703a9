timerig_add_test_suite(pps_tests
  SOURCES
    test_correlated_mean.cpp
    test_pps_procedure.cpp
    test_pulse_train.cpp
  LIBS timerig_pps_procedure
  LABELS pps)
