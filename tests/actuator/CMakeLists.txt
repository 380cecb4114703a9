timerig_add_test_suite(actuator_tests
  SOURCES
    test_dronecan.cpp
    test_commission.cpp
    test_mock_motor.cpp
  LIBS timerig_commission
  LABELS actuator)
