include(Catch)

# Catch2's main, compiled once and shared by every suite.
add_library(timerig_test_main STATIC support/catch_main.cpp)
target_link_libraries(timerig_test_main PUBLIC Catch2::Catch2)
target_compile_definitions(timerig_test_main PUBLIC
  TIMERIG_SOURCE_DIR="${CMAKE_SOURCE_DIR}" TIMERIG_BINARY_DIR="${CMAKE_BINARY_DIR}")

# timerig_add_test_suite(NAME SOURCES ... LIBS ... [LABELS ...])
# One executable per area; every TEST_CASE becomes its own ctest entry.
function(timerig_add_test_suite name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE timerig_test_main ${ARG_LIBS})
  catch_discover_tests(${name} TEST_PREFIX "${name}: " DISCOVERY_TIMEOUT 60)
  # The properties are set by a script of our own that ctest includes after the discovered tests:
  # Catch's own PROPERTIES go through a command line that flattens a list value (two labels) into
  # separate words, which turns every property after it (a RESOURCE_LOCK) into garbage.
  list(LENGTH ARG_PROPERTIES _count)
  math(EXPR _odd "${_count} % 2")
  if(_odd)
    message(FATAL_ERROR "timerig_add_test_suite(${name}): PROPERTIES takes name/value pairs, got '${ARG_PROPERTIES}'")
  endif()
  set(_properties "LABELS [==[${ARG_LABELS}]==]")
  while(ARG_PROPERTIES)
    list(POP_FRONT ARG_PROPERTIES _key _value)
    string(APPEND _properties " ${_key} [==[${_value}]==]")
  endwhile()
  set(_script "${CMAKE_CURRENT_BINARY_DIR}/${name}_properties.cmake")
  file(WRITE "${_script}" "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES ${_properties})\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${_script}")
endfunction()

# Benchmarks are a separate target, never part of the test run: `cmake --build build --target bench`.
add_custom_target(bench)

file(GLOB _suite_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_suite_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Benchmark executables build with the `bench` target that runs them, not with everything: the
# test build (and CI's sanitizer build) never needs them.
function(timerig_exclude_benchmarks dir)
  get_property(_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${_targets})
    if(t MATCHES "^bench_")
      set_property(TARGET ${t} PROPERTY EXCLUDE_FROM_ALL ON)
    endif()
  endforeach()
  get_property(_subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${_subdirs})
    timerig_exclude_benchmarks(${sub})
  endforeach()
endfunction()
timerig_exclude_benchmarks(${CMAKE_CURRENT_SOURCE_DIR})
