#include "session/session.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/progress/progress.hpp"
#include "core/sim/wiring.hpp"
#include "drivers/edges/canonical_edge_source.hpp"
#include "drivers/edges/mock/sim_edge_source.hpp"
#include "drivers/pipeline/camera/camera_pipeline.hpp"
#include "drivers/pipeline/mock/mock_latency_pipeline.hpp"
#include "rig/host/rig_edge_source.hpp"
#include "rig/sync/make_estimator.hpp"
#include "timerig_version.hpp"

namespace timerig {

bool is_valid_condition(const std::string& c) {
  return c == "cold" || c == "loaded" || c == "endurance" || c == "live";
}

/// Every device section, checked: the step that opens each.
struct Session::Parsed {
  std::optional<rig::host::RigSpec> rig;
  std::optional<drivers::camera::CameraRegistry::Opener> camera;
  std::optional<drivers::camera::CameraSettings> camera_settings;
  std::optional<drivers::PulseOutputRegistry::Opener> led;
  std::optional<drivers::PulseOutputRegistry::Opener> trigger;
  std::optional<drivers::EdgeInputRegistry::Opener> pps;
  int pps_rig_channel = -1;
  std::optional<can::CanBusRegistry::Opener> can;
  std::optional<can::CanSettings> can_settings;

  explicit Parsed(const config::Bench& bench) {
    if (bench.has("rig")) {
      rig = rig::host::parse_rig(bench);
    }
    if (bench.has("camera")) {
      const auto& section = bench.device("camera");
      camera = drivers::camera::camera_registry().parse(section, bench);
      camera_settings = drivers::camera::parse_camera_settings(section, section.driver);
    }
    for (const char* kind : {"led", "trigger"}) {
      if (bench.has(kind)) {
        (std::string(kind) == "led" ? led : trigger) =
            drivers::pulse_output_registry().parse(bench.device(kind), bench);
      }
    }
    if (bench.has("pps")) {
      pps = drivers::edge_input_registry().parse(bench.device("pps"), bench);
      pps_rig_channel = drivers::edge_rig_channel(bench.device("pps"));
    }
    if (bench.has("can")) {
      can = can::can_bus_registry().parse(bench.device("can"), bench);
      can_settings = can::parse_can_settings(bench.device("can"), {"mock"});
    }
  }
};

void Session::check_devices(const config::Bench& bench) { (void)Parsed(bench); }

std::vector<std::string> Session::cameras_with_trigger_input() {
  return drivers::camera::camera_registry().names(drivers::camera::kTriggerInputFeature);
}

Session::Session(SessionOptions options)
    : options_(std::move(options)),
      bench_(config::Bench::load(options_.bench_path)),
      seed_(options_.seed.value_or(bench_.seed().value_or(1))) {
  if (!is_valid_condition(options_.conditions)) {
    throw BadInput("--conditions: got \"" + options_.conditions + "\", expected cold, loaded, endurance or live");
  }
  parsed_ = std::make_unique<Parsed>(bench_);
  if (bench_.fully_simulated()) {
    world_ = std::make_unique<sim::SimWorld>(seed_);
    runtime_ = std::make_unique<SimRuntime>(*world_);
  } else {
    runtime_ = std::make_unique<RealRuntime>();
  }
  started_ = runtime_->now();
}

Session::~Session() {
  // The devices on the rig's channels and the pumps go before the rig, and the rig's clock sync
  // stops before the rig itself; the pipeline goes before the camera it may carry.
  pipeline_.reset();
  camera_pump_.reset();
  camera_.reset();
  can_.reset();
  pps_.reset();
  trigger_.reset();
  led_.reset();
  if (rig_) {
    rig_->sync().stop();
  }
  rig_.reset();
}

bool Session::interactive() const { return !options_.quiet && Progress::stderr_is_terminal(); }

double Session::elapsed_s() const { return to_seconds(runtime_->now() - started_); }

record::Provenance Session::provenance() const {
  record::Provenance p;
  p.bench_name = bench_.name();
  p.bench_file = bench_.file();
  p.conditions = options_.conditions;
  p.software_version = kSoftwareVersion;
  p.seed = seed_;
  p.simulated = world_ != nullptr;
  for (const auto& [kind, device] : bench_.devices()) {
    p.backends[kind] = device.driver;
  }
  return p;
}

void Session::finish(record::Record& record, const std::string& started_utc) {
  if (runtime_->stop_requested()) {
    record.mark_interrupted();
  }
  record.set_times(started_utc, runtime_->wall_clock().utc_iso());
}

drivers::camera::FrameSource& Session::camera() {
  if (!camera_) {
    (void)bench_.device("camera");  // names the missing section
    camera_ = (*parsed_->camera)(*this);
    // Real cameras do their I/O while the session waits; a simulated one acts from events.
    camera_pump_ = runtime_->add_pump([camera = camera_->device.get()](Duration max_wait) { camera->pump(max_wait); });
  }
  return *camera_->device;
}

bool Session::has_pipeline() const { return world_ != nullptr || bench_.has("camera"); }

drivers::pipeline::MessagePipeline& Session::pipeline() {
  if (!pipeline_) {
    if (world_) {
      pipeline_ = drivers::pipeline::open_mock_pipeline(*world_, bench_);
    } else if (bench_.has("camera")) {
      auto& frames = camera();
      pipeline_ = std::make_unique<drivers::pipeline::CameraPipeline>(
          frames, *runtime_, drivers::pipeline::software_trigger_rate(camera_settings()));
    } else {
      throw BadInput(bench_.file() +
                     ": no message pipeline: a real bench needs a camera: section (a simulated one has its "
                     "mock pipeline)");
    }
  }
  return *pipeline_;
}

const drivers::camera::CameraSettings& Session::camera_settings() const {
  (void)bench_.device("camera");
  return *parsed_->camera_settings;
}

drivers::PulseOutput& Session::led() {
  if (!led_) {
    (void)bench_.device("led");
    led_ = (*parsed_->led)(*this);
  }
  return *led_->device;
}

drivers::PulseOutput& Session::trigger() {
  if (!trigger_) {
    (void)bench_.device("trigger");
    trigger_ = (*parsed_->trigger)(*this);
  }
  return *trigger_->device;
}

drivers::EdgeInput& Session::pps() {
  if (!pps_) {
    (void)bench_.device("pps");
    pps_ = (*parsed_->pps)(*this);
  }
  return *pps_->device;
}

int Session::pps_rig_channel() const { return parsed_->pps_rig_channel; }

void Session::set_airframe(const config::Airframe& airframe) {
  if (can_ && airframe_ != &airframe) {
    throw std::logic_error("Session::set_airframe with another airframe after the CAN bus was opened");
  }
  airframe_ = &airframe;
}

can::CanBus& Session::can() {
  if (!can_) {
    (void)bench_.device("can");
    can_ = (*parsed_->can)(*this);
  }
  return *can_->device;
}

const can::CanSettings& Session::can_settings() const {
  (void)bench_.device("can");
  return *parsed_->can_settings;
}

void Session::use_rig(RigUse use) {
  if (rig_) {
    throw std::logic_error("Session::use_rig after the rig was opened");
  }
  rig_use_ = std::move(use);
}

rig::host::RigDevice& Session::rig() {
  if (!rig_) {
    (void)bench_.device("rig");
    rig_ = rig::host::open_rig(*parsed_->rig, *runtime_, rig::make_clock_sync_estimator(rig_use_.estimator));
  }
  return *rig_;
}

rig::host::RigDevice& Session::synced_rig() {
  auto& r = rig();
  rig::host::await_sync(r, *runtime_, rig_use_.sync);
  return r;
}

std::unique_ptr<drivers::RigEdgeSource> Session::rig_capture(int channel) {
  return std::make_unique<rig::host::RigCapturedEdgeSource>(rig(), static_cast<std::uint8_t>(channel));
}

std::unique_ptr<drivers::HostEdgeSource> Session::input_edges(int channel, std::string& capture) {
  if (bench_.has("rig")) {
    auto source = std::make_unique<rig::host::RigCapturedEdgeSource>(synced_rig(), static_cast<std::uint8_t>(channel));
    capture = "rig";
    return std::make_unique<drivers::CanonicalEdgeSource<domain::Rig>>(std::move(source));
  }
  if (world_) {
    const std::string line = sim::rig_input_line(channel);
    capture = "mock_line";
    return std::make_unique<drivers::SimEdgeSource>(*world_, line, line + " (mock capture)",
                                                    drivers::sim_capture_stamping());
  }
  throw BadInput(
      fmt::format("{}: rig input {} is to be captured, but the bench has no rig: section", bench_.file(), channel));
}

}  // namespace timerig
