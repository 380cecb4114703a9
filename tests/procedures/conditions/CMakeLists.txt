timerig_add_test_suite(conditions_tests
  SOURCES
    test_mann_kendall.cpp
    test_endurance.cpp
    test_load.cpp
  LIBS timerig_pipeline_latency
  LABELS conditions)
