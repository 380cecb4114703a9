# The software version recorded in every record: `git describe` of the source tree at configure
# time, or the project version when built outside git.
find_package(Git QUIET)
set(TIMERIG_GIT_DESCRIBE "v${PROJECT_VERSION}")
if(GIT_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/.git)
  execute_process(
    COMMAND ${GIT_EXECUTABLE} describe --always --tags --dirty
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    OUTPUT_VARIABLE _describe
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND _describe)
    set(TIMERIG_GIT_DESCRIBE "${PROJECT_VERSION}+g${_describe}")
  endif()
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/timerig_version.hpp @ONLY)
