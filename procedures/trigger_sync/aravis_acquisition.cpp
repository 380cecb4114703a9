#include "procedures/trigger_sync/aravis_acquisition.hpp"

#include <arv.h>

#include <memory>
#include <optional>

#include "core/errors.hpp"
#include "procedures/trigger_sync/trigger_line.hpp"

namespace timerig::trigger_sync {

namespace {

void check(GError* error, const std::string& what) {
  if (error != nullptr) {
    const std::string message = what + ": " + error->message;
    g_error_free(error);
    throw DeviceError("aravis: " + message);
  }
}

struct Unref {
  void operator()(gpointer p) const { g_object_unref(p); }
};

/// One Aravis camera set up for triggered acquisition, its stream and a pool of buffers.
class TriggeredStream {
 public:
  /// `source`: "Software" or a GenICam trigger input such as "Line0".
  TriggeredStream(const config::DeviceConfig& camera, const std::string& source) {
    const auto device = camera.node.string("device");
    if (device.rfind("Fake", 0) == 0) {
      arv_enable_interface("Fake");
    }
    GError* error = nullptr;
    cam_.reset(arv_camera_new(device.c_str(), &error));
    check(error, "opening " + device);
    arv_camera_set_exposure_time(cam_.get(), camera.node.number_or("exposure_us", 1000.0, config::Range::positive()),
                                 &error);
    check(error, "setting the exposure");
    // FrameStart on the rising edge of `source`, trigger mode on.
    arv_camera_set_trigger(cam_.get(), source.c_str(), &error);
    check(error, "selecting the " + source + " trigger");
    const auto payload = arv_camera_get_payload(cam_.get(), &error);
    check(error, "reading the payload size");
    stream_.reset(arv_camera_create_stream(cam_.get(), nullptr, nullptr, &error));
    check(error, "creating the stream");
    for (int i = 0; i < 16; ++i) {
      arv_stream_push_buffer(stream_.get(), arv_buffer_new_allocate(payload));
    }
  }
  ~TriggeredStream() { stop(); }
  TriggeredStream(const TriggeredStream&) = delete;
  TriggeredStream& operator=(const TriggeredStream&) = delete;

  void start() {
    GError* error = nullptr;
    arv_camera_start_acquisition(cam_.get(), &error);
    check(error, "starting the acquisition");
    running_ = true;
  }
  void stop() {
    if (running_) {
      arv_camera_stop_acquisition(cam_.get(), nullptr);
      running_ = false;
    }
  }
  void software_trigger() {
    GError* error = nullptr;
    arv_camera_software_trigger(cam_.get(), &error);
    check(error, "software trigger");
  }
  /// Waits at most `timeout` for a frame; a buffer that came back incomplete is recycled unseen.
  std::optional<TriggeredFrame> pop(Duration timeout, const Runtime& runtime) {
    ArvBuffer* buffer = arv_stream_timeout_pop_buffer(
        stream_.get(), static_cast<guint64>(std::max<std::int64_t>(0, timeout.count() / 1000)));
    if (buffer == nullptr) {
      return std::nullopt;
    }
    const HostTime arrival = runtime.now();
    std::optional<TriggeredFrame> frame;
    if (arv_buffer_get_status(buffer) == ARV_BUFFER_STATUS_SUCCESS) {
      frame = TriggeredFrame{arv_buffer_get_frame_id(buffer),
                             CameraTime::from_ns(static_cast<std::int64_t>(arv_buffer_get_timestamp(buffer))),
                             std::nullopt, arrival};
    }
    arv_stream_push_buffer(stream_.get(), buffer);
    return frame;
  }

 private:
  std::unique_ptr<ArvCamera, Unref> cam_;
  std::unique_ptr<ArvStream, Unref> stream_;
  bool running_ = false;
};

/// The host fires each trigger by writing the camera's TriggerSoftware register.
void acquire_software(Runtime& runtime, TriggeredStream& stream, const TriggerSyncOptions& options, Acquisition& a) {
  const Duration period = from_seconds(1.0 / options.rate_hz);
  HostTime next = runtime.now() + milliseconds(20);
  stream.start();
  for (std::size_t k = 0; k < options.triggers && !runtime.stop_requested(); ++k) {
    runtime.wait_until(next);
    next += period;
    const HostTime before = runtime.now();
    stream.software_trigger();
    const HostTime after = runtime.now();
    a.triggers.push_back({static_cast<std::uint32_t>(k + 1), before + (after - before) / 2, (after - before) / 2});
    // One trigger, at most one frame; a late frame is popped with the next trigger.
    if (auto frame = stream.pop(options.match.max_latency, runtime)) {
      a.frames.push_back(*frame);
    }
  }
  stream.stop();
}

/// The bench's trigger line (a rig output or a host GPIO) drives the camera's trigger input;
/// frames are popped by a runtime pump as they arrive, so their arrival stamps are prompt.
void acquire_on_line(Runtime& runtime, const config::Bench& bench, TriggeredStream& stream,
                     const TriggerSyncOptions& options, Acquisition& a) {
  auto* real = dynamic_cast<RealRuntime*>(&runtime);
  if (real == nullptr) {
    throw BadInput(bench.file() + ": an Aravis camera needs a bench with real devices");
  }
  TriggerLine line(bench, runtime);
  a.backend += ":" + line.name();
  line.name_rig_in(a);
  std::vector<TriggeredFrame> arrived;
  const auto pump = real->add_pump([&](Duration max_wait) {
    if (auto frame = stream.pop(max_wait, runtime)) {
      arrived.push_back(*frame);
    }
  });
  stream.start();
  line.fire(options, a.triggers, [&] {
    a.frames.insert(a.frames.end(), arrived.begin(), arrived.end());
    arrived.clear();
  });
  stream.stop();
}

}  // namespace

void acquire_aravis(Runtime& runtime, const config::Bench& bench, const TriggerSyncOptions& options, Acquisition& a) {
  const auto& camera = bench.device("camera");
  camera.node.expect_keys({"driver", "model", "device", "trigger", "exposure_us"});
  const auto trigger = camera.node.choice_or("trigger", {"software", "line0", "line1", "line2", "line3"}, "software");
  const std::string source = trigger == "software" ? "Software" : "Line" + trigger.substr(4);
  a.camera_model = camera.node.string_or("model", camera.node.string("device"));
  a.backend = "aravis:" + camera.node.string("device") + ":" + trigger;
  TriggeredStream stream(camera, source);
  if (trigger == "software") {
    acquire_software(runtime, stream, options, a);
  } else {
    acquire_on_line(runtime, bench, stream, options, a);
  }
}

Acquisition acquire_aravis(Runtime& runtime, const config::Bench& bench, const TriggerSyncOptions& options) {
  Acquisition a;
  acquire_aravis(runtime, bench, options, a);
  return a;
}

}  // namespace timerig::trigger_sync
