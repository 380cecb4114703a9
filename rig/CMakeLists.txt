# The rig board: protocol (shared with firmware), firmware core and ports, host driver, clock sync.
foreach(part protocol firmware host sync qemu)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
