#include "drivers/camera/aravis/aravis_camera.hpp"

#include <arv.h>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/camera/aravis/aravis_error.hpp"
#include "drivers/camera/aravis/aravis_stamps.hpp"
#include "drivers/camera/backends.hpp"

namespace timerig::drivers::camera {

AravisCamera::AravisCamera(const std::string& device_id, std::string model, int buffers, const HostClock& clock)
    : device_id_(device_id), model_(std::move(model)), buffers_(buffers), clock_(clock) {
  GError* error = nullptr;
  if (device_id.rfind("Fake", 0) == 0) {
    arv_enable_interface("Fake");  // Aravis's in-process fake camera (Fake_1) is off unless asked for
  }
  camera_ = arv_camera_new(device_id.empty() ? nullptr : device_id.c_str(), &error);
  throw_if_aravis_error(error, fmt::format("cannot open camera '{}'", device_id));
  if (camera_ == nullptr) {
    throw DeviceError(fmt::format("aravis: no camera '{}'", device_id));
  }
  gige_ = arv_camera_is_gv_device(camera_) != 0;
  control_lost_ = std::make_unique<AravisControlLostWatch>(arv_camera_get_device(camera_), device_id_);
  if (model_.empty() || model_ == "aravis") {
    const char* name = arv_camera_get_model_name(camera_, &error);
    throw_if_aravis_error(error, "model name");
    model_ = name != nullptr ? name : "aravis";
  }
}

AravisCamera::~AravisCamera() {
  if (running_) {
    GError* error = nullptr;
    arv_camera_stop_acquisition(camera_, &error);
    if (error != nullptr) {
      g_error_free(error);
    }
  }
  queue_.clear();
  destroy_stream();
  control_lost_.reset();
  g_clear_object(&camera_);
}

void AravisCamera::create_stream() {
  GError* error = nullptr;
  stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, &error);
  throw_if_aravis_error(error, "create stream");
  const guint payload = arv_camera_get_payload(camera_, &error);
  throw_if_aravis_error(error, "payload size");
  for (int i = 0; i < buffers_; ++i) {
    arv_stream_push_buffer(stream_, arv_buffer_new(payload, nullptr));
  }
}

void AravisCamera::destroy_stream() {
  // Frames still held elsewhere keep their own reference to the stream.
  g_clear_object(&stream_);
}

void AravisCamera::start() {
  if (running_) {
    return;
  }
  if (stream_ == nullptr) {
    create_stream();
  }
  GError* error = nullptr;
  arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, &error);
  throw_if_aravis_error(error, "acquisition mode");
  arv_camera_start_acquisition(camera_, &error);
  throw_if_aravis_error(error, "start acquisition");
  running_ = true;
}

void AravisCamera::stop() {
  if (!running_) {
    return;
  }
  running_ = false;
  GError* error = nullptr;
  arv_camera_stop_acquisition(camera_, &error);
  throw_if_aravis_error(error, "stop acquisition");
}

void AravisCamera::pump(Duration max_wait) {
  control_lost_->throw_if_lost();  // the procedure ends with what it has, its record flagged partial
  if (stream_ == nullptr) {
    return;
  }
  guint64 timeout_us = static_cast<guint64>(std::max<std::int64_t>(0, max_wait.count() / 1000));
  while (ArvBuffer* buffer = arv_stream_timeout_pop_buffer(stream_, timeout_us)) {
    timeout_us = 0;  // after the first frame, only take what is already there
    const HostTime arrival = clock_.now();
    const ArvBufferStatus status = arv_buffer_get_status(buffer);
    if (status != ARV_BUFFER_STATUS_SUCCESS && status != ARV_BUFFER_STATUS_MISSING_PACKETS) {
      ++counters_.failed;
      arv_stream_push_buffer(stream_, buffer);
      continue;
    }
    Frame frame;
    frame.raw_id = arv_buffer_get_frame_id(buffer);
    frame.id = gige_ ? gige_ids_.extend(frame.raw_id) : frame.raw_id;
    frame.width = arv_buffer_get_image_width(buffer);
    frame.height = arv_buffer_get_image_height(buffer);
    const ArvPixelFormat format = arv_buffer_get_image_pixel_format(buffer);
    frame.format = format == ARV_PIXEL_FORMAT_MONO_8    ? PixelFormat::mono8
                   : format == ARV_PIXEL_FORMAT_MONO_16 ? PixelFormat::mono16
                                                        : PixelFormat::other;
    frame.stride = frame.width * (frame.format == PixelFormat::mono16 ? 2 : 1);
    std::size_t size = 0;
    frame.data = static_cast<const std::uint8_t*>(arv_buffer_get_data(buffer, &size));
    frame.size = size;
    frame.incomplete = status == ARV_BUFFER_STATUS_MISSING_PACKETS;
    frame.arrival = arrival;
    if (const auto received = aravis_system_stamp_to_host(arv_buffer_get_system_timestamp(buffer))) {
      frame.driver_stamp = *received;
      frame.stamp_meaning = StampMeaning::unknown;
    }
    const guint64 device_ns = arv_buffer_get_timestamp(buffer);
    if (device_ns != 0) {
      frame.camera_stamp = CameraTime::from_ns(static_cast<std::int64_t>(device_ns));
    }
    // The buffer goes back to the stream when the last copy of the frame is released.
    ArvStream* stream = ARV_STREAM(g_object_ref(stream_));
    frame.owner = std::shared_ptr<const void>(buffer, [stream](const void* b) {
      arv_stream_push_buffer(stream, ARV_BUFFER(const_cast<void*>(b)));
      g_object_unref(stream);
    });
    ++counters_.delivered;
    counters_.incomplete += frame.incomplete ? 1 : 0;
    queue_.push_back(std::move(frame));
  }
}

std::vector<Frame> AravisCamera::take_frames() {
  std::vector<Frame> out(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
  queue_.clear();
  return out;
}

void AravisCamera::set_exposure(Duration exposure) {
  GError* error = nullptr;
  arv_camera_set_exposure_time(camera_, to_microseconds(exposure), &error);
  throw_if_aravis_error(error, "exposure");
}

void AravisCamera::set_gain(double gain) {
  GError* error = nullptr;
  arv_camera_set_gain(camera_, gain, &error);
  throw_if_aravis_error(error, "gain");
}

void AravisCamera::set_frame_rate(double fps) {
  GError* error = nullptr;
  arv_camera_set_frame_rate(camera_, fps, &error);
  throw_if_aravis_error(error, "frame rate");
}

void AravisCamera::set_trigger_mode(TriggerMode mode) {
  GError* error = nullptr;
  if (mode == TriggerMode::free_run) {
    arv_camera_clear_triggers(camera_, &error);
  } else {
    arv_camera_set_trigger(camera_, mode == TriggerMode::software ? "Software" : trigger_line_.c_str(), &error);
  }
  throw_if_aravis_error(error, "trigger mode");
}

void AravisCamera::software_trigger() {
  GError* error = nullptr;
  arv_camera_software_trigger(camera_, &error);
  throw_if_aravis_error(error, "software trigger");
}

void AravisCamera::set_roi(const Roi& roi) {
  if (running_) {
    throw DeviceError("aravis: the region can only change while stopped");
  }
  GError* error = nullptr;
  arv_camera_set_region(camera_, roi.x, roi.y, roi.width, roi.height, &error);
  throw_if_aravis_error(error, "region");
  destroy_stream();  // the payload size changed: new buffers on the next start
}

std::optional<Duration> AravisCamera::exposure() const {
  GError* error = nullptr;
  const double us = arv_camera_get_exposure_time(camera_, &error);
  if (error != nullptr) {
    g_error_free(error);
    return std::nullopt;
  }
  return from_microseconds(us);
}

std::optional<double> AravisCamera::frame_rate() const {
  GError* error = nullptr;
  const double fps = arv_camera_get_frame_rate(camera_, &error);
  if (error != nullptr) {
    g_error_free(error);
    return std::nullopt;
  }
  return fps;
}

std::unique_ptr<FrameSource> make_aravis_camera(const std::string& device_id, const std::string& model, int buffers,
                                                const HostClock& clock) {
  return std::make_unique<AravisCamera>(device_id, model, buffers, clock);
}

}  // namespace timerig::drivers::camera
