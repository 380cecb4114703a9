# The board's own code (TIM2 capture/compare, the clock tree, the USART link) built for the host
# against a simulated STM32 register file: what QEMU cannot run, since it emulates neither TIM2's
# capture/compare nor RCC.
timerig_add_test_suite(board_tests
  SOURCES simulated_stm32.cpp test_timing_io_interleaving.cpp test_timing_io_late.cpp test_timing_io_capture.cpp
          test_usart_link.cpp test_board_clock.cpp
  LIBS timerig_stm32f4_board_on_host fmt::fmt
  LABELS board)
