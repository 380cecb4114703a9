# The host side of the QEMU-run rig: starts the firmware in qemu-system-arm, links to its serial
# port through a unix socket, injects input edges through qtest; its rig-link backend is
# `rig: {driver: qemu}`.
add_library(timerig_rig_qemu STATIC
  qemu_link.cpp
  qemu_machine.cpp
  stream_socket_link.cpp
  qemu_rig_link_backend.cpp
)
target_link_libraries(timerig_rig_qemu PUBLIC timerig_core timerig_rig_protocol timerig_rig_host)
target_compile_definitions(timerig_rig_qemu PRIVATE TIMERIG_BUILD_DIR="${CMAKE_BINARY_DIR}")
