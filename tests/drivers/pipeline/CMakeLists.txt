timerig_add_test_suite(pipeline_tests
  SOURCES test_mock_latency_pipeline.cpp
  LIBS timerig_pipeline_mock
  LABELS pipeline)
