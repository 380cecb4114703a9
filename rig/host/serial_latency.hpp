#pragma once
// Making a serial port hand over short replies at once. A USB-UART bridge holds received bytes
// until its packet fills or its latency timer expires (16 ms by default on FTDI parts), so each
// short rig reply arrives late by up to that much, and the clock-sync offset is biased by up to half
// of it while its uncertainty stays small. Two knobs exist: the tty's ASYNC_LOW_LATENCY flag
// (TIOCSSERIAL; older ftdi_sio kernels also set the timer to 1 ms with it, current ones do not) and
// the bridge's `latency_timer` attribute in sysfs, found by walking up from the tty's device to its USB device. What
// was found and done goes into the record's provenance; when the timer stays high a warning says so and how to fix it.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace timerig::rig::host {

struct SerialLatencySettings {
  bool low_latency = false;                 ///< ASYNC_LOW_LATENCY is set on the port
  std::string low_latency_error;            ///< why it is not (a pseudo-terminal refuses TIOCSSERIAL)
  std::string usb_device;                   ///< "1-1.2 (0403:6001)" when the tty belongs to a USB device
  std::string latency_timer_path;           ///< the bridge's sysfs attribute, when it has one
  std::optional<int> latency_timer_was_ms;  ///< the timer as found
  std::optional<int> latency_timer_ms;      ///< the timer now
  std::string warning;                      ///< why replies may still be held back (empty when they are not)

  [[nodiscard]] nlohmann::json to_json() const;
};

/// The latency timer asked for: the smallest a bridge takes.
inline constexpr int kWantedLatencyTimerMs = 1;

/// Sets ASYNC_LOW_LATENCY on the open tty `fd` and lowers the latency timer of the USB-UART bridge
/// behind `path` to 1 ms where this user may. Never throws: what could not be done is in the result
/// (and `warning` when it leaves replies held back).
SerialLatencySettings lower_serial_latency(int fd, const std::string& path);

}  // namespace timerig::rig::host
