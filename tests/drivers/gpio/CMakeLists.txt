# libgpiod backends against umockdev's in-process ioctl emulation of a GPIO chip. Each test case is
# its own ctest entry run under umockdev-wrapper; without the wrapper the suite reports "skipped".
find_package(PkgConfig REQUIRED)
pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
find_program(UMOCKDEV_WRAPPER umockdev-wrapper)
if(UMOCKDEV_FOUND AND UMOCKDEV_WRAPPER)
  add_executable(gpio_umockdev_tests test_gpiod_umockdev.cpp)
  target_link_libraries(gpio_umockdev_tests PRIVATE Catch2::Catch2 timerig_gpio timerig_trigger_sync timerig_pulse_output_backends PkgConfig::UMOCKDEV)
  foreach(name
      "gpiod edges: kernel stamps, both polarities, debounce lockout"
      "gpiod edges: stamps of a CLOCK_REALTIME kernel are moved onto the canonical clock"
      "gpiod edges: v1 cannot see its kernel FIFO overflow; losses are unknown and a PPS train shows the gap"
      "gpiod output: a host-driven trigger pulse sets the line high then low at the scheduled times"
      "gpiod output: a pulse due while the one before is still high waits for its fall and is reported late"
      "trigger line: a bench's gpiod trigger drives each camera trigger pulse on the host line"
      "gpiod: a line the chip does not have is a device error")
    add_test(NAME "gpio_umockdev: ${name}" COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:gpio_umockdev_tests> "${name}")
    set_tests_properties("gpio_umockdev: ${name}" PROPERTIES LABELS gpio SKIP_RETURN_CODE 77 TIMEOUT 60)
    if(TIMERIG_SANITIZE)
      # The umockdev preload library is loaded ahead of the ASan runtime, and GLib keeps type data
      # for the life of the process: let ASan accept the order and skip leak reports of GLib's.
      set_tests_properties("gpio_umockdev: ${name}" PROPERTIES
        ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0")
    endif()
  endforeach()
else()
  add_test(NAME "gpio_umockdev: umockdev available"
           COMMAND sh -c "echo 'skipped: umockdev-wrapper or libumockdev-dev missing'; exit 77")
  set_tests_properties("gpio_umockdev: umockdev available" PROPERTIES SKIP_RETURN_CODE 77 LABELS gpio)
endif()
