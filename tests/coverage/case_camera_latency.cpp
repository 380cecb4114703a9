// Coverage of camera-latency's published quantities: a mock camera with random timing (rolling or
// global shutter, exposure, line time, stamp meaning and offset, pipeline stages) flashed by the
// LED of a mock wire or of a simulated rig (whose pulses reach canonical time through its clock
// sync: the LED's timing error is then shared by all flashes), run through the real procedure.

#include "tests/coverage/case_camera_latency.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "core/sim/rng.hpp"
#include "core/stats/latency_histogram.hpp"
#include "drivers/camera/mock/mock_camera.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "tests/coverage/sim_rig_truth.hpp"
#include "tests/support/scratch_dir.hpp"

namespace timerig::coverage {

namespace {

namespace cl = procedures::camera_latency;
using drivers::camera::MockCamera;
using nlohmann::json;

constexpr int kFlashes = 160;

struct CameraDraw {
  bool rolling = true;
  int width = 0;
  int height = 0;
  double fps = 0;
  double exposure_us = 0;
  double line_time_us = 0;
  std::string stamp;
  double stamp_offset_us = 0;
  std::string pipeline;
  double led_gain = 0;
  double noise = 0;
  double drop_prob = 0;
  int roi_x = 0;
  int roi_width = 0;
};

std::string random_pipeline(sim::Rng& rng) {
  std::string out = fmt::format("\n      - {{name: fixed, dist: fixed, value_us: {:.1f}}}", rng.uniform(200, 3000));
  const int stages = 1 + static_cast<int>(rng.uniform(0, 2.999));
  for (int i = 0; i < stages; ++i) {
    const double kind = rng.uniform();
    if (kind < 0.33) {
      const double lo = rng.uniform(0.1, 2.0);
      out += fmt::format("\n      - {{name: s{}, dist: uniform, min_ms: {:.3f}, max_ms: {:.3f}}}", i, lo,
                         lo + rng.uniform(0.3, 5.0));
    } else if (kind < 0.66) {
      out += fmt::format("\n      - {{name: s{}, dist: lognormal, median_ms: {:.3f}, sigma: {:.3f}}}", i,
                         rng.uniform(0.5, 6.0), rng.uniform(0.05, 0.5));
    } else {
      const double mean = rng.uniform(2.0, 5.0);
      out += fmt::format("\n      - {{name: s{}, dist: normal, mean_ms: {:.3f}, sd_ms: {:.3f}}}", i, mean,
                         rng.uniform(0.05, 0.25 * mean));
    }
  }
  return out;
}

CameraDraw draw_camera(sim::Rng& rng) {
  CameraDraw c;
  c.rolling = rng.bernoulli(0.5);
  c.width = 96 + 8 * static_cast<int>(rng.uniform(0, 20));
  c.height = 120 + 8 * static_cast<int>(rng.uniform(0, 16));
  if (c.rolling) {
    // A band of rows clear of the region's edges needs exposure/line time well below the height;
    // flashes at random phase light a frame when its readout spans a good part of the period.
    c.line_time_us = rng.uniform(25, 120);
    const double rows = rng.uniform(0.06, 0.3) * c.height;
    c.exposure_us = std::max(450.0, rows * c.line_time_us);
    const double span_us = c.line_time_us * (c.height - 1) + c.exposure_us;
    c.fps = std::clamp(rng.uniform(0.35, 0.8) * 1e6 / span_us, 10.0, 100.0);
  } else {
    c.fps = rng.uniform(20, 60);
    c.exposure_us = rng.uniform(std::max(500.0, 0.08e6 / c.fps), 0.6e6 / c.fps);
  }
  c.stamp = rng.bernoulli(0.5) ? "start_of_exposure" : "end_of_readout";
  c.stamp_offset_us = rng.uniform(-300, 600);
  c.pipeline = random_pipeline(rng);
  c.led_gain = rng.uniform(150, 800);
  c.noise = rng.uniform(0.5, 3.0);
  c.drop_prob = rng.uniform(0, 0.01);
  c.roi_width = 16 + static_cast<int>(rng.uniform(0, 24));
  c.roi_x = static_cast<int>(rng.uniform(0, c.width - c.roi_width));
  return c;
}

/// A simulated rig on a link of random quality, and its output 0 as the LED.
std::string rig_led_section(sim::Rng& rng) { return lossless_sim_rig_yaml(rng) + "led: {driver: rig, channel: 0}\n"; }

std::string mock_led_section(sim::Rng& rng) {
  return fmt::format("led: {{driver: mock, mock: {{jitter_us: {:.2f}}}}}\n", rng.uniform(0, 5));
}

std::string write_bench(std::uint64_t seed, const CameraDraw& c, const std::string& led) {
  const auto path = test::scratch_dir(fmt::format("coverage-camera-{}", seed)) / "bench.yaml";
  std::ofstream out(path);
  out << fmt::format(R"(bench: coverage-camera
seed: {}
camera:
  driver: mock
  model: cov-cam
  mock:
    width: {}
    height: {}
    fps: {:.3f}
    exposure_us: {:.1f}
    shutter: {}
    line_time_us: {:.3f}
    stamp: {}
    stamp_offset_us: {:.1f}
    clock: {{offset_s: 500.0, drift_ppm: 7.0}}
    pipeline:{}
    noise: {:.2f}
    drop_prob: {:.4f}
    led_roi: {{x: {}, y: 0, width: {}, height: {}}}
    led_gain: {:.1f}
{}procedures:
  camera_latency: {{sweep_flashes: 40}}
)",
                     seed, c.width, c.height, c.fps, c.exposure_us, c.rolling ? "rolling" : "global", c.line_time_us,
                     c.stamp, c.stamp_offset_us, c.pipeline, c.noise, c.drop_prob, c.roi_x, c.roi_width, c.height,
                     c.led_gain, led);
  return path.string();
}

/// The p50 and p99 of t_measure -> arrival: the fixed part plus the summed stages, by Monte Carlo
/// on a stream the camera never draws from.
std::pair<double, double> truth_quantiles(const MockCamera& camera, std::uint64_t seed) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.camera.truth");
  std::vector<double> ages;
  const double fixed_us = to_microseconds(camera.truth_measure_to_readout_end());
  constexpr int kDraws = 60000;
  ages.reserve(kDraws);
  for (int i = 0; i < kDraws; ++i) {
    Duration sum{0};
    for (const auto& stage : camera.truth_params().pipeline) {
      sum += stage.latency->sample(rng);
    }
    ages.push_back(fixed_us + to_microseconds(sum));
  }
  std::sort(ages.begin(), ages.end());
  return {stats::sample_quantile(ages, 0.5), stats::sample_quantile(ages, 0.99)};
}

void add_estimate(Tally& tally, const std::string& name, const json& e, double truth) {
  tally.add_sigma(name, e["value"].get<double>(), e["uncertainty_us"].get<double>(), truth);
}

/// A quantile published with its 95 % interval (`ci95_us`), either side possibly unbounded.
void add_quantile(Tally& tally, const std::string& name, const json& arrival, const std::string& key, double truth) {
  const auto side = [](const json& v, double unbounded) { return v.is_null() ? unbounded : v.get<double>(); };
  if (arrival.contains("ci95_us")) {
    const auto& ci = arrival["ci95_us"][key];
    tally.add_interval(name, side(ci[0], -INFINITY), side(ci[1], INFINITY), truth);
  } else {
    tally.add_sigma(name, arrival[key].get<double>(), arrival["uncertainty_us"][key].get<double>(), truth);
  }
}

void run_camera_case(std::uint64_t seed, Tally& tally, bool rig_led) {
  sim::Rng rng = sim::Rng::stream(seed, rig_led ? "coverage.camera.rig" : "coverage.camera.mock");
  const CameraDraw draw = draw_camera(rng);
  SessionOptions so;
  so.bench_path = write_bench(seed, draw, rig_led ? rig_led_section(rng) : mock_led_section(rng));
  so.seed = seed;
  so.quiet = true;
  Session session(so);
  const auto& mock = dynamic_cast<const MockCamera&>(session.camera());
  const auto record = cl::run(session, cl::options_from_bench(session.bench(), kFlashes)).to_json();
  if (record["outcome"] != "characterized") {
    throw std::runtime_error(fmt::format("camera-latency coverage ({} LED) seed {}: {} ({})", rig_led ? "rig" : "mock",
                                         seed, record["outcome"].get<std::string>(), record.value("error", "")));
  }
  const auto& r = record["results"];
  const std::string prefix =
      fmt::format("camera/{}_led/{} ", rig_led ? "rig" : "mock", draw.rolling ? "rolling" : "global");
  if ((r["shutter"] == "rolling") != draw.rolling) {
    throw std::runtime_error(
        fmt::format("camera-latency coverage seed {}: shutter {} misread", seed, r["shutter"].get<std::string>()));
  }
  add_estimate(tally, prefix + "exposure_us", r["exposure_us"], to_microseconds(mock.truth_params().exposure));
  if (draw.rolling) {
    add_estimate(tally, prefix + "line_time_us", r["line_time_us"], to_microseconds(mock.truth_params().line_time));
  }
  add_estimate(tally, prefix + "stamp_to_measure_us", r["stamp_to_measure_us"],
               to_microseconds(mock.truth_stamp_to_measure()));
  const auto [p50, p99] = truth_quantiles(mock, seed);
  add_quantile(tally, prefix + "p50", r["measure_to_arrival_us"], "p50", p50);
  add_quantile(tally, prefix + "p99", r["measure_to_arrival_us"], "p99", p99);
}

}  // namespace

void camera_latency_mock_led_case(std::uint64_t seed, Tally& tally) { run_camera_case(seed, tally, false); }
void camera_latency_rig_led_case(std::uint64_t seed, Tally& tally) { run_camera_case(seed, tally, true); }

}  // namespace timerig::coverage
