# The host side of the QEMU-run rig: starts the firmware in qemu-system-arm, links to its serial
# port through a unix socket, injects input edges through qtest, and registers `driver: qemu` (and
# the board's `driver: serial`) with the rig factory.
add_library(timerig_rig_qemu STATIC
  qemu_link.cpp
  qemu_machine.cpp
  stream_socket_link.cpp
)
target_link_libraries(timerig_rig_qemu PUBLIC timerig_core timerig_rig_protocol timerig_rig_host)
target_compile_definitions(timerig_rig_qemu PRIVATE TIMERIG_BUILD_DIR="${CMAKE_BINARY_DIR}")

# An object library: its static registration must not be dropped by the linker as unreferenced.
add_library(timerig_rig_qemu_driver OBJECT qemu_rig_driver.cpp)
target_link_libraries(timerig_rig_qemu_driver PUBLIC timerig_rig_qemu)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_rig_qemu_driver)
