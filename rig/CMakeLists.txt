# The rig board: protocol (shared with firmware), firmware core and ports, the simulated rig, host
# driver, clock sync, and the QEMU-run firmware.
foreach(part protocol firmware sim host sync qemu)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

# Every rig-link backend, listed once (rig_links.cpp), and the check of a bench's `rig:` section.
add_library(timerig_rig_links STATIC rig_links.cpp)
target_link_libraries(timerig_rig_links PUBLIC timerig_rig_host timerig_rig_host_links timerig_rig_sim timerig_rig_qemu)
