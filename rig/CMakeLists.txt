# The rig board: protocol (shared with firmware), firmware core and ports, the simulated rig, host
# driver, clock sync.
foreach(part protocol firmware sim host sync qemu)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
