# The wire protocol: header-only and freestanding, shared by the firmware and the host.
add_library(timerig_rig_protocol INTERFACE)
target_include_directories(timerig_rig_protocol INTERFACE ${PROJECT_SOURCE_DIR})
