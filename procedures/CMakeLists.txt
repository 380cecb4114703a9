# What a bench session runs; each procedure lives in its own folder.
#
# A procedure sees devices through their capabilities only, so a new backend never touches a
# procedure: timerig_add_procedure refuses a link to a backend target, and the build (and the ctest
# entry "layering: ...") refuses a backend header included from here.
set(TIMERIG_BACKEND_TARGETS
  timerig_camera_mock timerig_camera_v4l2 timerig_camera_aravis timerig_camera_libcamera
  timerig_output_mock timerig_gpio timerig_edges_mock timerig_edges_rfc2783
  timerig_can_mock timerig_can_socketcan timerig_pipeline_mock timerig_pipeline_camera
  timerig_rig_host_links timerig_rig_sim timerig_rig_qemu timerig_rig_links)

# timerig_add_procedure(NAME SOURCES ... [LINKS ...]): a procedure's library on the session and
# the capability interfaces (LINKS: interfaces and other procedure libraries).
function(timerig_add_procedure name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS" ${ARGN})
  foreach(lib ${ARG_LINKS})
    if(lib IN_LIST TIMERIG_BACKEND_TARGETS OR lib MATCHES "_backends$")
      message(FATAL_ERROR "${name} links the backend target ${lib}: a procedure links the capability interfaces only")
    endif()
  endforeach()
  add_library(${name} STATIC ${ARG_SOURCES})
  target_link_libraries(${name} PUBLIC timerig_session ${ARG_LINKS})
  set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS ${name})
endfunction()

# The same rule for headers, at build time: every build greps the procedures' sources for a backend
# include (tests/procedures/check_no_backend_includes.sh) and fails on one.
file(GLOB_RECURSE _procedure_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
set(_layering_script ${CMAKE_SOURCE_DIR}/tests/procedures/check_no_backend_includes.sh)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/no_backend_includes.stamp
  COMMAND bash ${_layering_script} ${CMAKE_SOURCE_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/no_backend_includes.stamp
  DEPENDS ${_procedure_sources} ${_layering_script}
  COMMENT "Checking that no file under procedures/ includes a backend header"
  VERBATIM)
add_custom_target(timerig_procedures_layering ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/no_backend_includes.stamp)

file(GLOB _procedure_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_procedure_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
