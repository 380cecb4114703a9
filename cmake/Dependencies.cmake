# The field's libraries, as Debian 12 ships them: CMake configs where Debian has them,
# pkg-config imported targets otherwise.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(SQLite3 REQUIRED)
find_package(PostgreSQL REQUIRED)
find_package(Catch2 2.13 REQUIRED)
find_package(tinyxml2 REQUIRED)
# libsdformat12 only checks what the SDF export writes (tests): optional for building timerig.
find_package(sdformat12 QUIET)

pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod<2)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# libcap: the `timerig` front passes file capabilities on to timerig-bench (cli/front_main.cpp).
pkg_check_modules(LIBCAP REQUIRED IMPORTED_TARGET libcap)
# libjpeg-turbo through its libjpeg API: region decodes of MJPEG frames, and encoding them (restart
# markers need the libjpeg API; TurboJPEG 2.1 cannot write them).
pkg_check_modules(LIBJPEG REQUIRED IMPORTED_TARGET libjpeg)

# yaml-cpp 0.7's config names its target without a namespace.
if(TARGET yaml-cpp AND NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp ALIAS yaml-cpp)
endif()
