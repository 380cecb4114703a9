# CAN. The capability: the bus interface, frames, the keys every `can:` section takes, the registry
# type, and the DroneCAN ESC protocol over any bus (timerig_can). Backends: SocketCAN (socketcan/)
# and the simulated bus with the airframe's simulated ESCs and motors (mock/);
# timerig_can_backends lists them (can_bus_backends.cpp).
add_library(timerig_can STATIC
  can_frame.cpp
  can_settings.cpp
  dronecan/bit_stream.cpp
  dronecan/transfer.cpp
  dronecan/esc_messages.cpp
  dronecan/esc_link.cpp
)
target_link_libraries(timerig_can PUBLIC timerig_core fmt::fmt)

add_library(timerig_can_mock STATIC
  mock/mock_can_bus.cpp
  mock/motor_model.cpp
  mock/mock_motor_params.cpp
  mock/mock_esc.cpp
  mock/mock_can_bus_backend.cpp
)
target_link_libraries(timerig_can_mock PUBLIC timerig_can)

add_library(timerig_can_socketcan STATIC socketcan/can_socket.cpp socketcan/socketcan_bus.cpp socketcan/socketcan_bus_backend.cpp)
target_link_libraries(timerig_can_socketcan PUBLIC timerig_can)

add_library(timerig_can_backends STATIC can_bus_backends.cpp)
target_link_libraries(timerig_can_backends PUBLIC timerig_can timerig_can_mock timerig_can_socketcan)

# libFuzzer target of the DroneCAN decoders (clang only): -DTIMERIG_FUZZ=ON.
if(TIMERIG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TIMERIG_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_executable(fuzz_dronecan_decoder fuzz/fuzz_dronecan_decoder.cpp dronecan/bit_stream.cpp dronecan/transfer.cpp
                                       dronecan/esc_messages.cpp can_frame.cpp)
  target_compile_options(fuzz_dronecan_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_dronecan_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
