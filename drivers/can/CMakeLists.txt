# CAN: the bus interface with its SocketCAN and simulated backends, the DroneCAN ESC protocol, the
# simulated ESCs with their motors.
add_library(timerig_can STATIC
  can_frame.cpp
  socketcan/can_socket.cpp
  socketcan/socketcan_bus.cpp
  mock/mock_can_bus.cpp
  dronecan/bit_stream.cpp
  dronecan/transfer.cpp
  dronecan/esc_messages.cpp
  dronecan/esc_link.cpp
  mock/motor_model.cpp
  mock/mock_motor_params.cpp
  mock/mock_esc.cpp
)
target_link_libraries(timerig_can PUBLIC timerig_core fmt::fmt)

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
