# The host side of the QEMU-run rig: starts the firmware in qemu-system-arm, links to its serial
# port through a unix socket, injects input edges through qtest.
add_library(timerig_rig_qemu STATIC
  qemu_machine.cpp
  stream_socket_link.cpp
)
target_link_libraries(timerig_rig_qemu PUBLIC timerig_core timerig_rig_protocol)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_rig_qemu)
