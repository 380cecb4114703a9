#include "procedures/trigger_sync/aravis_triggered_stream.hpp"

#include <arv.h>

#include <algorithm>

#include "core/errors.hpp"
#include "drivers/camera/aravis/aravis_error.hpp"
#include "drivers/camera/aravis/aravis_stamps.hpp"

namespace timerig::trigger_sync {

void TriggeredStream::Unref::operator()(void* object) const { g_object_unref(object); }

TriggeredStream::TriggeredStream(const config::DeviceConfig& camera, const std::string& source)
    : device_id_(camera.node.string("device")) {
  if (device_id_.rfind("Fake", 0) == 0) {
    arv_enable_interface("Fake");
  }
  GError* error = nullptr;
  cam_.reset(arv_camera_new(device_id_.c_str(), &error));
  drivers::camera::throw_if_aravis_error(error, "opening " + device_id_);
  control_lost_ =
      std::make_unique<drivers::camera::AravisControlLostWatch>(arv_camera_get_device(cam_.get()), device_id_);
  arv_camera_set_exposure_time(cam_.get(), camera.node.number_or("exposure_us", 1000.0, config::Range::positive()),
                               &error);
  drivers::camera::throw_if_aravis_error(error, "setting the exposure");
  // FrameStart on the rising edge of `source`, trigger mode on.
  arv_camera_set_trigger(cam_.get(), source.c_str(), &error);
  drivers::camera::throw_if_aravis_error(error, "selecting the " + source + " trigger");
  const auto payload = arv_camera_get_payload(cam_.get(), &error);
  drivers::camera::throw_if_aravis_error(error, "reading the payload size");
  stream_.reset(arv_camera_create_stream(cam_.get(), nullptr, nullptr, &error));
  drivers::camera::throw_if_aravis_error(error, "creating the stream");
  for (int i = 0; i < 16; ++i) {
    arv_stream_push_buffer(stream_.get(), arv_buffer_new_allocate(payload));
  }
}

TriggeredStream::~TriggeredStream() { stop(); }

void TriggeredStream::start() {
  GError* error = nullptr;
  arv_camera_start_acquisition(cam_.get(), &error);
  drivers::camera::throw_if_aravis_error(error, "starting the acquisition");
  running_ = true;
}

void TriggeredStream::stop() {
  if (running_) {
    arv_camera_stop_acquisition(cam_.get(), nullptr);
    running_ = false;
  }
}

void TriggeredStream::software_trigger() {
  control_lost_->throw_if_lost();
  GError* error = nullptr;
  arv_camera_software_trigger(cam_.get(), &error);
  drivers::camera::throw_if_aravis_error(error, "software trigger");
}

std::optional<TriggeredFrame> TriggeredStream::pop(Duration timeout, const Runtime& runtime) {
  control_lost_->throw_if_lost();
  ArvBuffer* buffer = arv_stream_timeout_pop_buffer(
      stream_.get(), static_cast<guint64>(std::max<std::int64_t>(0, timeout.count() / 1000)));
  if (buffer == nullptr) {
    return std::nullopt;
  }
  // Received when its leader packet came, not when this pop got to it: a frame popped a trigger
  // late must not look a trigger late.
  const HostTime arrival =
      drivers::camera::aravis_system_stamp_to_host(arv_buffer_get_system_timestamp(buffer)).value_or(runtime.now());
  std::optional<TriggeredFrame> frame;
  if (arv_buffer_get_status(buffer) == ARV_BUFFER_STATUS_SUCCESS) {
    frame = TriggeredFrame{arv_buffer_get_frame_id(buffer),
                           CameraTime::from_ns(static_cast<std::int64_t>(arv_buffer_get_timestamp(buffer))),
                           std::nullopt, arrival};
  }
  arv_stream_push_buffer(stream_.get(), buffer);
  return frame;
}

}  // namespace timerig::trigger_sync
