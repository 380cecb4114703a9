#pragma once
// A rig link over a serial port (termios): a USB-UART bridge or a CDC-ACM device at `baud`, 8N1, raw.
//
// Arrival stamps are corrected for the bytes' time on the wire: a read returns a chunk whose last
// byte has just arrived, and every byte before it arrived one byte time (10 bits / baud) earlier.
// The chunk is handed on in pieces that end at each frame delimiter (0x00), each stamped with when
// its delimiter arrived, so a frame's stamp does not include the bytes that followed it.
//
// On open the port is made to deliver short replies at once (ASYNC_LOW_LATENCY, and a USB-UART
// bridge's latency timer lowered to 1 ms where permitted: serial_latency.hpp); what was found and
// done is the link's provenance, and a timer that stays high is warned about.

#include <memory>
#include <string>

#include "core/time/clock.hpp"
#include "rig/host/link.hpp"
#include "rig/host/serial_latency.hpp"

namespace timerig::rig::host {

class SerialLink final : public Link {
 public:
  /// Opens and configures `path`. Throws DeviceError when it cannot, BadInput for a baud rate
  /// termios does not have.
  SerialLink(const std::string& path, std::uint32_t baud, const HostClock& clock);
  ~SerialLink() override;

  [[nodiscard]] std::string name() const override { return "serial:" + path_; }
  [[nodiscard]] Duration byte_time() const { return byte_time_; }
  [[nodiscard]] const SerialLatencySettings& latency_settings() const { return latency_; }
  [[nodiscard]] nlohmann::json provenance() const override;

 protected:
  void do_write(std::span<const std::uint8_t> bytes) override;
  void do_poll(Duration max_wait) override;
  void do_close() override;

 private:
  std::string path_;
  std::uint32_t baud_;
  int fd_ = -1;
  Duration byte_time_;
  SerialLatencySettings latency_;
  const HostClock& clock_;
};

}  // namespace timerig::rig::host
