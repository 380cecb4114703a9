# The rig firmware: the portable core and its ports.
add_subdirectory(core)
file(GLOB _ports LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/ports/*)
foreach(port ${_ports})
  if(IS_DIRECTORY ${port} AND EXISTS ${port}/CMakeLists.txt)
    add_subdirectory(${port})
  endif()
endforeach()
