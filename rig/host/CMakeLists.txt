# The host driver of the rig: links (sim, HID, USB bulk, serial), the protocol client, background clock sync,
# pulse outputs, and the factory from the bench's `rig:` section.
add_library(timerig_rig_host STATIC
  hid_link.cpp
  rig_client.cpp
  rig_device.cpp
  rig_edge_source.cpp
  rig_pulse_output.cpp
  rig_sync.cpp
  serial_latency.cpp
  serial_link.cpp
  usb_link.cpp
)
target_link_libraries(timerig_rig_host PUBLIC timerig_rig_protocol timerig_rig_sim timerig_rig_sync timerig_core
                                              PkgConfig::HIDAPI PkgConfig::LIBUSB)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_rig_host)
