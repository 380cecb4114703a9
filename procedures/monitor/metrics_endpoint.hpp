#pragma once
// `timerig monitor --metrics HOST:PORT`: the server, what it serves, and the wall-clock pace, as
// one object the monitor's loop feeds once a second.

#include <string>

#include "procedures/monitor/metrics_exporter.hpp"
#include "procedures/monitor/metrics_server.hpp"
#include "procedures/monitor/wall_clock_pacer.hpp"

namespace timerig::procedures::monitor {

class MetricsEndpoint {
 public:
  MetricsEndpoint(const std::string& host_port, std::string bench, std::string rig_serial)
      : server_(host_port), collector_(std::move(bench), std::move(rig_serial)) {}

  [[nodiscard]] MetricsCollector& collector() { return collector_; }
  [[nodiscard]] std::string url() const { return server_.url(); }

  /// Serves what the collector holds now, then waits until `elapsed` has passed on the wall clock.
  void publish_and_pace(Duration elapsed) {
    server_.publish(to_prometheus_text(collector_.metrics()));
    pacer_.wait_until(elapsed);
  }

 private:
  MetricsServer server_;
  MetricsCollector collector_;
  WallClockPacer pacer_;
};

}  // namespace timerig::procedures::monitor
