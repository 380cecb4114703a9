# The session every procedure runs in; each procedure lives in its own folder.
add_library(timerig_procedures STATIC
  session.cpp
)
target_link_libraries(timerig_procedures PUBLIC timerig_core)

file(GLOB _procedure_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_procedure_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
