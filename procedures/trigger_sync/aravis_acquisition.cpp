#include "procedures/trigger_sync/aravis_acquisition.hpp"

#include <arv.h>

#include <memory>

#include "core/errors.hpp"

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
}  // namespace

Acquisition acquire_aravis(Runtime& runtime, const config::DeviceConfig& camera, const TriggerSyncOptions& options) {
  camera.node.expect_keys({"driver", "model", "device", "trigger", "exposure_us"});
  const auto device = camera.node.string("device");
  const auto trigger = camera.node.choice_or("trigger", {"software"}, "software");
  if (device.rfind("Fake", 0) == 0) {
    arv_enable_interface("Fake");
  }
  GError* error = nullptr;
  std::unique_ptr<ArvCamera, Unref> cam(arv_camera_new(device.c_str(), &error));
  check(error, "opening " + device);
  arv_camera_set_exposure_time(cam.get(), camera.node.number_or("exposure_us", 1000.0, config::Range::positive()),
                               &error);
  check(error, "setting the exposure");
  arv_camera_set_trigger(cam.get(), "Software", &error);
  check(error, "selecting the " + trigger + " trigger");
  const auto payload = arv_camera_get_payload(cam.get(), &error);
  check(error, "reading the payload size");
  std::unique_ptr<ArvStream, Unref> stream(arv_camera_create_stream(cam.get(), nullptr, nullptr, &error));
  check(error, "creating the stream");
  for (int i = 0; i < 8; ++i) {
    arv_stream_push_buffer(stream.get(), arv_buffer_new_allocate(payload));
  }
  arv_camera_start_acquisition(cam.get(), &error);
  check(error, "starting the acquisition");

  Acquisition a;
  a.camera_model = camera.node.string_or("model", device);
  a.backend = "aravis:" + device + ":" + trigger;
  const Duration period = from_seconds(1.0 / options.rate_hz);
  HostTime next = runtime.now() + milliseconds(20);
  for (std::size_t k = 0; k < options.triggers && !runtime.stop_requested(); ++k) {
    runtime.wait_until(next);
    next += period;
    const HostTime before = runtime.now();
    arv_camera_software_trigger(cam.get(), &error);
    const HostTime after = runtime.now();
    check(error, "software trigger");
    a.triggers.push_back({static_cast<std::uint32_t>(k + 1), before + (after - before) / 2, (after - before) / 2});
    const auto timeout_us = static_cast<guint64>(options.match.max_latency.count() / 1000);
    while (ArvBuffer* buffer = arv_stream_timeout_pop_buffer(stream.get(), timeout_us)) {
      const HostTime arrival = runtime.now();
      if (arv_buffer_get_status(buffer) == ARV_BUFFER_STATUS_SUCCESS) {
        a.frames.push_back({arv_buffer_get_frame_id(buffer),
                            CameraTime::from_ns(static_cast<std::int64_t>(arv_buffer_get_timestamp(buffer))),
                            std::nullopt, arrival});
      }
      arv_stream_push_buffer(stream.get(), buffer);
      break;  // one trigger, at most one frame; a late frame is popped with the next trigger
    }
  }
  arv_camera_stop_acquisition(cam.get(), nullptr);
  return a;
}

}  // namespace timerig::trigger_sync
