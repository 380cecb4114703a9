# Tests of the USB links against umockdev-emulated devices. They run under umockdev-wrapper (its
# preload library redirects /dev and /sys into the test bed), as one ctest entry each.
find_program(UMOCKDEV_WRAPPER umockdev-wrapper)
if(TARGET PkgConfig::UMOCKDEV AND UMOCKDEV_WRAPPER)
  add_executable(rig_hid_umockdev_tests test_hid_link_umockdev.cpp)
  target_link_libraries(rig_hid_umockdev_tests PRIVATE timerig_test_main timerig_rig_host timerig_rig_firmware_core
                                                       PkgConfig::UMOCKDEV)
  add_test(NAME "rig_umockdev: HID link over an emulated hidraw node"
           COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:rig_hid_umockdev_tests>)
  set_tests_properties("rig_umockdev: HID link over an emulated hidraw node" PROPERTIES LABELS rig)
  add_executable(rig_usb_umockdev_tests test_usb_link_umockdev.cpp)
  target_link_libraries(rig_usb_umockdev_tests PRIVATE timerig_test_main timerig_rig_host timerig_rig_firmware_core
                                                       PkgConfig::UMOCKDEV)
  add_test(NAME "rig_umockdev: USB bulk link over emulated usbdevfs"
           COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:rig_usb_umockdev_tests>)
  # Alone: it measures how soon packets are stamped after they arrive.
  set_tests_properties("rig_umockdev: USB bulk link over emulated usbdevfs" PROPERTIES LABELS rig RUN_SERIAL TRUE)
  add_executable(rig_serial_umockdev_tests test_serial_link_umockdev.cpp)
  target_link_libraries(rig_serial_umockdev_tests PRIVATE timerig_test_main timerig_rig_qemu PkgConfig::UMOCKDEV)
  add_test(NAME "rig_umockdev: serial link on an emulated USB-UART bridge"
           COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:rig_serial_umockdev_tests>)
  set_tests_properties("rig_umockdev: serial link on an emulated USB-UART bridge" PROPERTIES LABELS rig)
  if(TIMERIG_SANITIZE)
    # The preload library comes before the ASan runtime in LD_PRELOAD, and GLib keeps its
    # one-time allocations for the process's life: neither is a finding about our code.
    set_tests_properties("rig_umockdev: HID link over an emulated hidraw node"
                         "rig_umockdev: USB bulk link over emulated usbdevfs"
                         "rig_umockdev: serial link on an emulated USB-UART bridge"
                         PROPERTIES ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0:abort_on_error=1")
  endif()
else()
  add_test(NAME "rig_umockdev: HID link over an emulated hidraw node"
           COMMAND sh -c "echo 'skipped: umockdev (umockdev-wrapper, libumockdev-dev) not installed'; exit 77")
  set_tests_properties("rig_umockdev: HID link over an emulated hidraw node" PROPERTIES SKIP_RETURN_CODE 77 LABELS rig)
  add_test(NAME "rig_umockdev: USB bulk link over emulated usbdevfs"
           COMMAND sh -c "echo 'skipped: umockdev (umockdev-wrapper, libumockdev-dev) not installed'; exit 77")
  set_tests_properties("rig_umockdev: USB bulk link over emulated usbdevfs" PROPERTIES SKIP_RETURN_CODE 77 LABELS rig)
  add_test(NAME "rig_umockdev: serial link on an emulated USB-UART bridge"
           COMMAND sh -c "echo 'skipped: umockdev (umockdev-wrapper, libumockdev-dev) not installed'; exit 77")
  set_tests_properties("rig_umockdev: serial link on an emulated USB-UART bridge"
                       PROPERTIES SKIP_RETURN_CODE 77 LABELS rig)
endif()
