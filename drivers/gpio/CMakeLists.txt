# GPIO lines through libgpiod v1: edge capture with kernel stamps and a debounce policy, and output
# lines for host-driven triggers.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
add_library(timerig_gpio STATIC
  gpiod_edge_source.cpp
  gpiod_line_output.cpp
)
target_link_libraries(timerig_gpio PUBLIC timerig_core PRIVATE PkgConfig::GPIOD)
