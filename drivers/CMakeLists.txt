# Third-party devices: one interface per capability, real backends beside mocks. Each capability
# folder has its own CMakeLists.txt.
file(GLOB _driver_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_driver_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
