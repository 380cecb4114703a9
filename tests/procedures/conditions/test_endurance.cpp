#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "procedures/conditions/endurance.hpp"
#include "procedures/pipeline_latency/pipeline_latency.hpp"
#include "tests/support/schema.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;

namespace {
/// A mocked bench whose pipeline has a slowly leaking stage (or not): the ground truth the
/// endurance analysis never sees.
std::string write_bench(const std::string& tag, double leak_us_per_min, const std::string& extra = "") {
  const auto dir = test::scratch_dir("endurance-" + tag);
  const auto path = dir / (tag + ".yaml");
  std::ofstream out(path);
  out << "bench: endurance-" << tag << "\nseed: 11\nrig: {driver: sim, serial: SIM-E}\n"
      << "procedures:\n  endurance: {window_s: 120}\n  pipeline_latency:\n    rate_hz: 50\n    stages:\n"
      << "      - {name: exposure_readout, dist: fixed, value_ms: 4}\n"
      << "      - {name: driver_queue, dist: uniform, min_ms: 0.5, max_ms: 3, leak_us_per_min: " << leak_us_per_min
      << "}\n"
      << "      - {name: usb, dist: lognormal, median_ms: 2, sigma: 0.25}\n"
      << "    link_service: {dist: fixed, value_us: 300}\n"
      << extra;
  return path.string();
}

record::Record run(const std::string& bench, const std::string& conditions, Duration duration) {
  SessionOptions o;
  o.bench_path = bench;
  o.conditions = conditions;
  o.quiet = true;
  Session session(o);
  return procedures::run_pipeline_latency(session, {.duration = duration});
}
}  // namespace

TEST_CASE("an endurance run with a slowly leaking stage is flagged as creeping") {
  // 10 us per minute: after two hours the stage is 1.2 ms slower, about 12 % of the p99.
  const auto rec = run(write_bench("leak", 10.0), "endurance", seconds(7200));
  const auto j = rec.to_json();
  const auto& e = j["results"]["endurance"];
  CHECK(e["windows"].size() == 60);
  CHECK(e["creeping"] == true);
  CHECK(e["mann_kendall"]["p_value"].get<double>() < 1e-6);
  // Sen's slope recovers the leak: 10 us/min × 2 min per window.
  CHECK(e["mann_kendall"]["sen_slope_us_per_window"].get<double>() == Approx(20.0).margin(6.0));
  CHECK(rec.outcome() == record::RecordOutcome::fail);
  CHECK(e["memory_flat"] == true);
  CHECK(test::validate_record_json(j, "endurance-leak") == 0);
}

TEST_CASE("the same endurance run without the leak passes with flat memory") {
  const auto rec = run(write_bench("flat", 0.0), "endurance", seconds(7200));
  const auto j = rec.to_json();
  const auto& e = j["results"]["endurance"];
  CHECK(e["windows"].size() == 60);
  CHECK(e["creeping"] == false);
  CHECK(std::abs(e["creep_pct"].get<double>()) < 2.0);
  CHECK(rec.outcome() == record::RecordOutcome::pass);
  // Streaming histograms: every window holds the same bounded structure, whatever its length.
  std::size_t lo = SIZE_MAX, hi = 0;
  for (const auto& w : e["windows"]) {
    lo = std::min<std::size_t>(lo, w["histogram_bytes"].get<std::size_t>());
    hi = std::max<std::size_t>(hi, w["histogram_bytes"].get<std::size_t>());
  }
  CHECK(static_cast<double>(hi) / static_cast<double>(lo) < 1.5);
  CHECK(e["memory_flat"] == true);
  const auto& plots = j["raw"]["plots"];
  CHECK(plots.size() == 3);  // latency histogram, windowed p99, memory per window
}

TEST_CASE("endurance windows close on time and judge memory growth") {
  conditions::EnduranceConfig c;
  c.window = seconds(10);
  c.max_memory_growth = 2.0;
  std::size_t rss = 1000;
  conditions::EnduranceWindows w(c, HostTime::from_ns(0), [&rss] { return std::optional<std::size_t>(rss += 500); });
  for (int s = 0; s < 60; ++s) {
    w.add(HostTime::from_ns(0) + seconds(s), milliseconds(5));
  }
  const auto v = w.finish(HostTime::from_ns(0) + seconds(60));
  REQUIRE(w.windows().size() == 6);
  CHECK(w.windows()[0].n == 10);
  CHECK(w.windows()[5].end_s == Approx(60.0));
  CHECK_FALSE(v.creeping);
  // A leak in the process itself: 1500 kB at the first window, 4000 kB at the last.
  CHECK(v.memory_growth == Approx(4000.0 / 1500.0));
  CHECK_FALSE(v.memory_flat);
}

TEST_CASE("loaded conditions add mock traffic that queues on the shared link") {
  const std::string traffic =
      "load:\n  mock: {traffic_hz: 1500, service: {dist: uniform, min_us: 100, max_us: 1000}}\n";
  const auto bench = write_bench("loaded", 0.0, traffic);
  const auto cold = run(bench, "cold", seconds(120)).to_json();
  const auto loaded = run(bench, "loaded", seconds(120)).to_json();
  CHECK(loaded["results"]["traffic_messages"].get<double>() == Approx(1500 * 120).epsilon(0.02));
  // Utilisation ~0.83 of the link: the p99 grows by milliseconds of queueing.
  CHECK(loaded["results"]["latency_ms"]["p99"].get<double>() >
        cold["results"]["latency_ms"]["p99"].get<double>() + 1.0);
  CHECK(loaded["results"]["load"].get<std::string>().find("1500 Hz") != std::string::npos);
  CHECK(loaded["conditions"] == "loaded");
}
