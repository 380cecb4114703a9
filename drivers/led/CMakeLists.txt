# LED (pulse) outputs: the mock on a world line and the factory that builds the bench's `led:` section.
add_library(timerig_led STATIC
  ../output/mock/mock_pulse_output.cpp
  led_factory.cpp
)
target_link_libraries(timerig_led PUBLIC timerig_core)
