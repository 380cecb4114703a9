add_executable(timerig
  main.cpp
  cli_common.cpp
  cmd_demo.cpp
  cmd_validate.cpp
  demo_steps.cpp
)
target_link_libraries(timerig PRIVATE timerig_procedures CLI11::CLI11)
# The CLI is built at build/timerig, where the README and the tests expect it.
set_target_properties(timerig PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
