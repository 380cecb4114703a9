cmake_minimum_required(VERSION 3.25)
project(timerig VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # The default build: optimised, with line tables (-g1: a backtrace names file and line) but not
  # the full debug information, which costs a sixth of the build's time. Ask for RelWithDebInfo or
  # Debug by name to get it.
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
  set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "" FORCE)
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "" FORCE)
endif()

option(TIMERIG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TIMERIG_FIRMWARE "Cross-build the rig firmware (arm-none-eabi) when the toolchain exists" ON)
option(TIMERIG_FUZZ "Build libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Warnings)
include(Dependencies)
include(Version)

# lld links the ~150 executables (the test suites above all) three to four times faster than GNU
# ld: a sixth of a clean build's time, most of an incremental one's. GNU ld where lld is missing.
include(CheckLinkerFlag)
check_linker_flag(CXX "-fuse-ld=lld" TIMERIG_HAVE_LLD)
if(TIMERIG_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()

if(TIMERIG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

enable_testing()

# Everything includes from the repository root ("core/time/timestamp.hpp"), so a path says where a
# header lives.
include_directories(${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Modules, in dependency order: core <- drivers <- rig <- session <- procedures; calibration,
# reports <- cli.
foreach(module core drivers rig session calibration procedures reports cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(tests)
