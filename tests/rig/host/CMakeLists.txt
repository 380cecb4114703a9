timerig_add_test_suite(rig_host_tests
  SOURCES test_rig_pulse_output.cpp test_rig_edge_source.cpp
  LIBS timerig_rig_host
  LABELS rig)

# The termios serial link needs no hardware: a pseudo-terminal stands in for the USB-UART bridge.
timerig_add_test_suite(serial_link_tests
  SOURCES test_serial_link.cpp
  LIBS timerig_rig_qemu
  LABELS rig)

include(${CMAKE_CURRENT_SOURCE_DIR}/umockdev.cmake)
