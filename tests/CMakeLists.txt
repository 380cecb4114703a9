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
  catch_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES LABELS "${ARG_LABELS}" ${ARG_PROPERTIES}
                       DISCOVERY_TIMEOUT 60)
endfunction()

# Benchmarks are a separate target, never part of the test run: `cmake --build build --target bench`.
add_custom_target(bench)

file(GLOB _suite_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_suite_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
