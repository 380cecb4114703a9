timerig_add_test_suite(camera_tests
  SOURCES
    test_mock_camera.cpp
    test_camera_latency.cpp
  LIBS timerig_camera_latency
  LABELS camera)
