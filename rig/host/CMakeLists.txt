# The host driver of the rig (the rig capability): the link interface, the protocol client,
# background clock sync, pulse outputs and input captures on its channels, the rig-link registry
# type. The link backends over real transports (HID, USB bulk, serial) are their own target.
add_library(timerig_rig_host STATIC
  rig_client.cpp
  rig_device.cpp
  rig_edge_source.cpp
  rig_pulse_output.cpp
  rig_sync.cpp
)
target_link_libraries(timerig_rig_host PUBLIC timerig_rig_protocol timerig_rig_sync timerig_core)

add_library(timerig_rig_host_links STATIC
  hid_link.cpp
  usb_link.cpp
  serial_latency.cpp
  serial_link.cpp
  serial_link_backend.cpp
)
target_link_libraries(timerig_rig_host_links PUBLIC timerig_rig_host PRIVATE PkgConfig::HIDAPI PkgConfig::LIBUSB)
