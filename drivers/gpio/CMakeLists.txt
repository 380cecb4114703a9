# GPIO lines through libgpiod v1 (a backend of two capabilities): edge capture with kernel stamps
# and a debounce policy (`pps: {driver: gpiod}`), and output lines for host-driven pulses
# (`led:`/`trigger: {driver: gpiod}`).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
add_library(timerig_gpio STATIC
  gpiod_edge_source.cpp
  gpiod_line_output.cpp
  gpiod_edge_input_backend.cpp
  gpiod_pulse_output_backend.cpp
)
target_link_libraries(timerig_gpio PUBLIC timerig_core timerig_edges timerig_pulse_output timerig_edges_rfc2783
                                   PRIVATE PkgConfig::GPIOD)
