# The board's own code (TIM2 capture and compare, the clock tree, the USART link) built for the
# host against a simulated register file that a test installs (simulated_registers.hpp), so that
# tests/board can drive it register by register. The MCU and QEMU images never see this build.
add_library(timerig_stm32f4_board_on_host STATIC
  ${CMAKE_CURRENT_LIST_DIR}/timing_io_board.cpp
  ${CMAKE_CURRENT_LIST_DIR}/board_clock.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rig_timer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/usart_link.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simulated_registers.cpp)
target_compile_definitions(timerig_stm32f4_board_on_host PUBLIC TIMERIG_SIMULATED_REGISTERS)
target_include_directories(timerig_stm32f4_board_on_host PUBLIC ${CMAKE_CURRENT_LIST_DIR})
