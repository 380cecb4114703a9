# The firmware core on the host's simulated clock: the sim rig of mocked benches.
add_library(timerig_rig_sim STATIC sim_rig.cpp sim_rig_config.cpp)
target_link_libraries(timerig_rig_sim PUBLIC timerig_rig_firmware_core timerig_core)
