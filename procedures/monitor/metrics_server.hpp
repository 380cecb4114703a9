#pragma once
// Serves the latest metrics text on http://HOST:PORT/metrics (cpp-httplib, on a thread of its own)
// while the monitor runs: each published snapshot replaces the one before, and a scrape before the
// first one gets 503.

#include <memory>
#include <string>

namespace timerig::procedures::monitor {

class MetricsServer {
 public:
  /// Listens on `host_port` ("127.0.0.1:9464", "[::1]:9464"; port 0 takes a free one). BadInput
  /// for an address that is not HOST:PORT, DeviceError when the address cannot be listened on.
  explicit MetricsServer(const std::string& host_port);
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

  /// Replaces what /metrics answers.
  void publish(std::string text);
  [[nodiscard]] int port() const;
  /// http://HOST:PORT/metrics
  [[nodiscard]] std::string url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace timerig::procedures::monitor
