#pragma once
// A rig link over a connected stream socket: QEMU's unix-socket serial chardev, or a TCP bridge.
// Bytes are stamped on the host clock handed in, right after the read that returned them.

#include <memory>
#include <string>

#include "core/time/clock.hpp"
#include "rig/host/link.hpp"

namespace timerig::rig::host {

class StreamSocketLink final : public Link {
 public:
  /// Connects to a unix stream socket, retrying for up to `connect_timeout` while the server
  /// (QEMU starting up) has not created it yet. Throws DeviceError when it never answers.
  static std::unique_ptr<StreamSocketLink> connect_unix(const std::string& path, const HostClock& clock,
                                                        Duration connect_timeout);
  /// Takes ownership of a connected socket.
  StreamSocketLink(int fd, std::string name, const HostClock& clock);
  ~StreamSocketLink() override;

  [[nodiscard]] std::string name() const override { return name_; }

 protected:
  void do_write(std::span<const std::uint8_t> bytes) override;
  void do_poll(Duration max_wait) override;
  void do_close() override;

 private:
  int fd_;
  std::string name_;
  const HostClock& clock_;
};

/// Connects a unix stream socket at `path`, retrying until `timeout`; returns the fd or -1.
int connect_unix_socket(const std::string& path, Duration timeout);

}  // namespace timerig::rig::host
