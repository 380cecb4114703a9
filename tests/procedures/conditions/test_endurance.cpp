#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <vector>

#include "procedures/conditions/endurance.hpp"
#include "procedures/pipeline_latency/pipeline_latency.hpp"
#include "tests/support/bench_file.hpp"
#include "tests/support/schema.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;

namespace {
/// A mocked bench whose pipeline has a slowly leaking stage (or not): the ground truth the
/// endurance analysis never sees.
std::string write_bench(const std::string& tag, double leak_us_per_min, const std::string& extra = "") {
  std::ostringstream out;
  out << "bench: endurance-" << tag << "\nseed: 11\nrig: {driver: sim, serial: SIM-E}\n"
      << "procedures:\n  endurance: {window_s: 120}\n  pipeline_latency:\n    rate_hz: 50\n    stages:\n"
      << "      - {name: exposure_readout, dist: fixed, value_ms: 4}\n"
      << "      - {name: driver_queue, dist: uniform, min_ms: 0.5, max_ms: 3, leak_us_per_min: " << leak_us_per_min
      << "}\n"
      << "      - {name: usb, dist: lognormal, median_ms: 2, sigma: 0.25}\n"
      << "    link_service: {dist: fixed, value_us: 300}\n"
      << extra;
  return test::write_bench("endurance-" + tag, out.str());
}

/// `before` may add to the simulated world (a deliberate leak) before the run starts.
record::Record run(const std::string& bench, const std::string& conditions, Duration duration,
                   const std::function<void(Session&)>& before = nullptr) {
  SessionOptions o;
  o.bench_path = bench;
  o.conditions = conditions;
  o.quiet = true;
  Session session(o);
  if (before) {
    before(session);
  }
  return procedures::pipeline_latency::run(session, {.duration = duration});
}

/// Every simulated second, `bytes` more of the process's memory is taken, written and kept.
class MemoryLeak {
 public:
  MemoryLeak(sim::SimWorld& world, std::size_t bytes) : world_(world), bytes_(bytes) { leak(); }

 private:
  void leak() {
    kept_.emplace_back(bytes_, static_cast<char>(kept_.size()));
    world_.scheduler().schedule_after(seconds(1), [this] { leak(); });
  }
  sim::SimWorld& world_;
  std::size_t bytes_;
  std::vector<std::vector<char>> kept_;
};

/// Every simulated second, an event that never comes due.
class PendingPile {
 public:
  explicit PendingPile(sim::EventScheduler& scheduler) : scheduler_(scheduler) { pile(); }

 private:
  void pile() {
    scheduler_.schedule_after(seconds(3'600'000), [] {});
    scheduler_.schedule_after(seconds(1), [this] { pile(); });
  }
  sim::EventScheduler& scheduler_;
};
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
  // The process's resident memory and the world's pending work, window by window, stay flat too.
  CHECK(e["windows"][0].contains("rss_kb"));
  CHECK(e["windows"][0].contains("live_objects"));
  CHECK(e["memory_creeping"] == false);
  CHECK(e["live_objects_creeping"] == false);
  CHECK(e["memory_flat"] == true);
  const auto& plots = j["raw"]["plots"];
  CHECK(plots.size() == 3);  // latency histogram, windowed p99, memory per window
}

TEST_CASE("endurance windows close on time and judge memory growth") {
  procedures::conditions::EnduranceConfig c;
  c.window = seconds(10);
  c.max_memory_growth = 2.0;
  std::size_t rss = 1000;
  procedures::conditions::EnduranceWindows w(c, HostTime::from_ns(0),
                                             [&rss] { return std::optional<std::size_t>(rss += 500); });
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
  // The record's evidence: the traffic the bench names, and what was sent.
  CHECK(loaded["results"]["load"]["settings"]["mock"]["traffic_hz"] == 1500.0);
  CHECK(loaded["results"]["load"]["achieved"]["traffic_messages"] == loaded["results"]["traffic_messages"]);
  CHECK(loaded["conditions"] == "loaded");
}

TEST_CASE("endurance: a process that leaks memory fails the run, simulated bench or not") {
  // 4 KiB a simulated second: about 480 KiB a window, 28 MB over the run, while every latency and
  // every streaming histogram stays as it was.
  std::unique_ptr<MemoryLeak> leak;
  const auto rec = run(write_bench("rss-leak", 0.0), "endurance", seconds(7200),
                       [&leak](Session& s) { leak = std::make_unique<MemoryLeak>(*s.world(), 4096); });
  const auto j = rec.to_json();
  const auto& e = j["results"]["endurance"];
  INFO(e.dump(1));
  CHECK(e["creeping"] == false);
  CHECK(e["windows"][0].contains("rss_kb"));
  CHECK(e["memory_creeping"] == true);
  CHECK(e["memory_creep_kb"].get<double>() > 10000.0);
  CHECK(e["memory_flat"] == false);
  CHECK(rec.outcome() == record::RecordOutcome::fail);
}

TEST_CASE("endurance: work that piles up in the simulated world fails the run") {
  // Every simulated second an event is scheduled that never comes due: the world's pending work
  // grows without bound although no latency shows it.
  std::unique_ptr<PendingPile> pile;
  const auto rec = run(write_bench("objects-leak", 0.0), "endurance", seconds(7200),
                       [&pile](Session& s) { pile = std::make_unique<PendingPile>(s.world()->scheduler()); });
  const auto j = rec.to_json();
  const auto& e = j["results"]["endurance"];
  INFO(e.dump(1));
  CHECK(e["live_objects_creeping"] == true);
  CHECK(e["memory_flat"] == false);
  CHECK(rec.outcome() == record::RecordOutcome::fail);
}
