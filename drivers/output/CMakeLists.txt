# Pulse outputs (an LED, a camera trigger). The capability: the PulseOutput interface, the wire a
# section drives in the simulated world, the registry type (timerig_pulse_output). Backends: the
# mock wire (mock/), a host GPIO line (drivers/gpio), a rig channel (through the DeviceContext's
# rig); timerig_pulse_output_backends lists them (pulse_output_backends.cpp).
add_library(timerig_pulse_output INTERFACE)
target_link_libraries(timerig_pulse_output INTERFACE timerig_core)

add_library(timerig_output_mock STATIC mock/mock_pulse_output.cpp mock/mock_pulse_output_backend.cpp)
target_link_libraries(timerig_output_mock PUBLIC timerig_pulse_output)

add_library(timerig_pulse_output_backends STATIC pulse_output_backends.cpp rig_pulse_output_backend.cpp)
target_link_libraries(timerig_pulse_output_backends PUBLIC timerig_pulse_output timerig_output_mock timerig_gpio)
