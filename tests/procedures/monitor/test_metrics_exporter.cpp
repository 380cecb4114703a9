// The monitor's Prometheus metrics: the exposition text (families, labels, summaries, the error
// bound when the sync publishes one), what the collector makes of the health monitor's seconds,
// and the HTTP endpoint serving it.

#include <httplib.h>
#include <catch2/catch.hpp>

#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "procedures/monitor/health_monitor.hpp"
#include "procedures/monitor/metrics_exporter.hpp"
#include "procedures/monitor/metrics_server.hpp"

using namespace timerig;
using namespace timerig::procedures::monitor;

namespace {

HostTime at_s(double s) { return HostTime::from_ns(0) + from_seconds(s); }

std::vector<std::string> lines_of(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) {
      out.push_back(line);
    }
  }
  return out;
}

MonitorMetrics example() {
  MonitorMetrics m;
  m.bench = "lab \"north\"\\bench";
  m.rig_serial = "RIG-7";
  AdapterMetrics cam;
  cam.adapter = "camera";
  cam.camera_model = "acme-gs-640";
  cam.latency = {{{0.5, 0.004}, {0.99, 0.0071}}, 12.5, 3000};
  cam.staleness_s = 0.02;
  cam.messages_total = 3000;
  cam.dropped_frames_total = 6;
  cam.alarms = {{"stale", false}, {"p99_budget", true}};
  cam.alarms_total = {{"p99_budget", 4}};
  m.adapters.push_back(cam);
  ClockSyncMetrics s;
  s.offset_s = 12.5000123;
  s.uncertainty_s = 4e-6;
  s.error_bound_s = 3.1e-4;
  s.converged = true;
  s.exchanges_total = 80;
  s.rejected_total = 3;
  m.sync = s;
  return m;
}

}  // namespace

TEST_CASE("metrics text: one HELP and TYPE per family, escaped labels, summaries in seconds") {
  const std::string text = to_prometheus_text(example());
  for (const char* family : {"timerig_frame_age_seconds", "timerig_frames_dropped_total", "timerig_watchdog_alarm",
                             "timerig_clock_offset_seconds", "timerig_clock_offset_error_bound_seconds"}) {
    INFO(family);
    CHECK(lines_of(text, fmt::format("# TYPE {} ", family)).size() == 1);
    CHECK(lines_of(text, fmt::format("# HELP {} ", family)).size() == 1);
  }
  CHECK(lines_of(text, "# TYPE timerig_frame_age_seconds summary").size() == 1);
  CHECK(lines_of(text, "# TYPE timerig_clock_sync_exchanges_total counter").size() == 1);
  const std::string labels = R"(bench="lab \"north\"\\bench",rig_serial="RIG-7",adapter="camera")";
  CHECK(lines_of(text, "timerig_frame_age_seconds{" + labels + R"(,camera_model="acme-gs-640",quantile="0.99"} 0.0071)")
            .size() == 1);
  CHECK(lines_of(text, "timerig_frame_age_seconds_count{" + labels + R"(,camera_model="acme-gs-640"} 3000)").size() ==
        1);
  CHECK(lines_of(text, "timerig_watchdog_alarm{" + labels + R"(,alarm="p99_budget"} 1)").size() == 1);
  CHECK(lines_of(text, "timerig_watchdog_alarms_total{" + labels + R"(,alarm="stale"} 0)").size() == 1);
  CHECK(lines_of(text,
                 R"(timerig_clock_offset_error_bound_seconds{bench="lab \"north\"\\bench",rig_serial="RIG-7"} 0.00031)")
            .size() == 1);
  CHECK(lines_of(text,
                 R"(timerig_clock_sync_rejected_exchanges_total{bench="lab \"north\"\\bench",rig_serial="RIG-7"} 3)")
            .size() == 1);
  // A sync without a published bound has no bound series; a bench without a rig has no clock series.
  auto no_bound = example();
  no_bound.sync->error_bound_s.reset();
  CHECK(to_prometheus_text(no_bound).find("error_bound") == std::string::npos);
  auto no_rig = example();
  no_rig.sync.reset();
  no_rig.rig_serial.clear();
  const std::string rigless = to_prometheus_text(no_rig);
  CHECK(rigless.find("timerig_clock_") == std::string::npos);
  CHECK(rigless.find("rig_serial") == std::string::npos);
}

TEST_CASE("the collector turns the monitor's seconds into gauges and counters") {
  MonitorConfig c;
  c.stale_after = milliseconds(500);
  c.budget_p99_ms = 10.0;
  HealthMonitor health(c, at_s(0));
  const auto cam = health.add_adapter("pipeline");
  MetricsCollector collector("mock-bench", "");
  collector.set_camera("pipeline", "acme-gs-640");
  // Two seconds at 4 ms, then the publisher stops for three.
  for (int s = 0; s < 5; ++s) {
    if (s < 2) {
      for (int k = 0; k < 10; ++k) {
        health.observe(cam, at_s(s + 0.1 * k), milliseconds(4));
      }
    }
    collector.update(health, health.tick(at_s(s + 1)));
  }
  collector.set_dropped_frames("pipeline", 2);
  const auto& a = collector.metrics().adapters.at(0);
  CHECK(a.camera_model == "acme-gs-640");
  CHECK(a.messages_total == 20);
  CHECK(a.latency.count == 20);
  CHECK(a.latency.sum_s == Approx(0.08));
  REQUIRE(a.latency.quantiles.size() == 2);
  CHECK(a.latency.quantiles[1].second == Approx(0.004).epsilon(0.003));
  CHECK(a.alarms.at("stale"));             // stale now
  CHECK(a.alarms_total.at("stale") == 3);  // for the last three seconds
  CHECK_FALSE(a.alarms.at("p99_budget"));
  CHECK(*a.staleness_s == Approx(3.1));  // last published at 1.9 s
  CHECK(*a.dropped_frames_total == 2);
}

TEST_CASE("the metrics endpoint serves the latest text over HTTP, 503 before the first") {
  MetricsServer server("127.0.0.1:0");
  REQUIRE(server.port() > 0);
  CHECK(server.url() == fmt::format("http://127.0.0.1:{}/metrics", server.port()));
  httplib::Client client("127.0.0.1", server.port());
  auto before = client.Get("/metrics");
  REQUIRE(before);
  CHECK(before->status == 503);
  server.publish("timerig_x 1\n");
  server.publish(to_prometheus_text(example()));
  auto after = client.Get("/metrics");
  REQUIRE(after);
  CHECK(after->status == 200);
  CHECK(after->get_header_value("Content-Type") == "text/plain; version=0.0.4; charset=utf-8");
  CHECK(after->body == to_prometheus_text(example()));
  CHECK(client.Get("/other")->status == 404);
  CHECK_THROWS_AS(MetricsServer("localhost"), BadInput);
  CHECK_THROWS_WITH(MetricsServer("127.0.0.1:http"), Catch::Contains("expected HOST:PORT"));
  CHECK_THROWS_AS(MetricsServer(fmt::format("127.0.0.1:{}", server.port())), DeviceError);  // taken
}
