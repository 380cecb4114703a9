#include "drivers/camera/aravis/aravis_camera.hpp"

#include <arv.h>

#include <array>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/errors.hpp"
#include "drivers/camera/aravis/aravis_error.hpp"
#include "drivers/camera/aravis/aravis_stamps.hpp"
#include "drivers/camera/backends.hpp"

namespace timerig::drivers::camera {

namespace {
struct GenicamCode {
  ArvPixelFormat code;
  PixelFormat format;
  int bit_depth;
};

// PFNC codes Aravis knows; MIPI CSI-2 packing (bayer_rggb10p) has no GenICam equivalent (PFNC's
// BayerRG10p packs LSB first), and GenICam has no nv12, yu12 or mjpeg stream format.
constexpr std::array<GenicamCode, 12> kGenicam{{
    {ARV_PIXEL_FORMAT_MONO_8, PixelFormat::mono8, 8},
    {ARV_PIXEL_FORMAT_MONO_16, PixelFormat::mono16, 16},
    {ARV_PIXEL_FORMAT_MONO_12, PixelFormat::mono16, 12},
    {ARV_PIXEL_FORMAT_MONO_10, PixelFormat::mono16, 10},
    {ARV_PIXEL_FORMAT_YUV_422_YUYV_PACKED, PixelFormat::yuyv, 8},  // PFNC YUV422_8
    {ARV_PIXEL_FORMAT_YUV_422_PACKED, PixelFormat::uyvy, 8},       // GigE Vision YUV422Packed: UYVY
    {ARV_PIXEL_FORMAT_BAYER_RG_8, PixelFormat::bayer_rggb8, 8},
    {ARV_PIXEL_FORMAT_BAYER_GR_8, PixelFormat::bayer_grbg8, 8},
    {ARV_PIXEL_FORMAT_BAYER_GB_8, PixelFormat::bayer_gbrg8, 8},
    {ARV_PIXEL_FORMAT_BAYER_BG_8, PixelFormat::bayer_bggr8, 8},
    {ARV_PIXEL_FORMAT_BAYER_RG_10, PixelFormat::bayer_rggb10, 10},
    {ARV_PIXEL_FORMAT_BAYER_RG_12, PixelFormat::bayer_rggb12, 12},
}};

const GenicamCode* from_genicam(ArvPixelFormat code) {
  for (const auto& c : kGenicam) {
    if (c.code == code) {
      return &c;
    }
  }
  return nullptr;
}
}  // namespace

AravisCamera::AravisCamera(const AravisOptions& options, const HostClock& clock)
    : AravisCamera(options.device_id, options.model, options.buffers, clock) {
  GError* error = nullptr;
  if (options.stream.pixel_format) {
    set_pixel_format(*options.stream.pixel_format);
  }
  if (options.stream.width || options.stream.height) {
    gint x = 0;
    gint y = 0;
    gint w = 0;
    gint h = 0;
    arv_camera_get_region(camera_, &x, &y, &w, &h, &error);
    throw_if_aravis_error(error, "region");
    set_roi({x, y, options.stream.width.value_or(w), options.stream.height.value_or(h)});
  }
  if (options.stream.exposure) {
    set_exposure(*options.stream.exposure);
  }
  if (options.stream.fps && options.trigger.value_or(TriggerMode::free_run) == TriggerMode::free_run) {
    set_frame_rate(*options.stream.fps);
  }
  if (options.trigger) {
    set_trigger_mode(*options.trigger);
  }
  if (from_genicam(arv_camera_get_pixel_format(camera_, &error)) == nullptr) {
    throw_if_aravis_error(error, "pixel format");
    throw DeviceError(
        fmt::format("aravis {}: the camera streams a pixel format timerig cannot read; set "
                    "camera.pixel_format (timerig reads {})",
                    device_id_, pixel_format_names()));
  }
}

void AravisCamera::set_pixel_format(PixelFormat format) {
  GError* error = nullptr;
  guint n = 0;
  gint64* listed = arv_camera_dup_available_pixel_formats(camera_, &n, &error);
  throw_if_aravis_error(error, "available pixel formats");
  std::optional<ArvPixelFormat> chosen;
  for (const auto& c : kGenicam) {
    for (guint i = 0; i < n && !chosen && c.format == format; ++i) {
      if (static_cast<ArvPixelFormat>(listed[i]) == c.code) {
        chosen = c.code;
      }
    }
  }
  g_free(listed);
  if (!chosen) {
    const char** names = arv_camera_dup_available_pixel_formats_as_strings(camera_, &n, &error);
    throw_if_aravis_error(error, "available pixel formats");
    std::string offered;
    for (guint i = 0; i < n; ++i) {
      offered += (offered.empty() ? "" : ", ") + std::string(names[i] != nullptr ? names[i] : "?");
    }
    g_free(static_cast<void*>(names));
    throw DeviceError(fmt::format("aravis {}: pixel_format {} is not among the camera's formats ({})", device_id_,
                                  to_string(format), offered.empty() ? "none" : offered));
  }
  arv_camera_set_pixel_format(camera_, *chosen, &error);
  throw_if_aravis_error(error, "pixel format");
  destroy_stream();  // the payload size follows the format
}

std::optional<StreamSettings> AravisCamera::settings() const {
  GError* error = nullptr;
  const ArvPixelFormat code = arv_camera_get_pixel_format(camera_, &error);
  if (error != nullptr) {
    g_error_free(error);
    return std::nullopt;
  }
  const GenicamCode* known = from_genicam(code);
  if (known == nullptr) {
    return std::nullopt;
  }
  StreamSettings s;
  s.pixel_format = known->format;
  s.bit_depth = known->bit_depth;
  const char* name = arv_camera_get_pixel_format_as_string(camera_, &error);
  if (error != nullptr) {
    g_clear_error(&error);
  }
  s.device_format = name != nullptr ? name : "";
  gint x = 0;
  gint y = 0;
  arv_camera_get_region(camera_, &x, &y, &s.width, &s.height, &error);
  if (error != nullptr) {
    g_clear_error(&error);
  }
  s.stride = static_cast<int>(min_stride(s.pixel_format, s.width));
  s.fps = frame_rate();
  s.exposure = exposure();
  return s;
}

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
  if (gige_) {
    const guint64 tick_hz =
        arv_gv_device_get_timestamp_tick_frequency(ARV_GV_DEVICE(arv_camera_get_device(camera_)), &error);
    throw_if_aravis_error(error, "timestamp tick frequency");
    host_time_stamps_ = tick_hz == 0;
    if (host_time_stamps_) {
      spdlog::warn(
          "aravis {}: the camera reports a timestamp tick frequency of 0; its buffers carry host time, "
          "not a camera clock",
          device_id_);
    }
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
  drops_.restart();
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
    const GenicamCode* format = from_genicam(arv_buffer_get_image_pixel_format(buffer));
    if (format == nullptr) {
      ++counters_.failed;  // a format changed behind our back: nothing to read it with
      arv_stream_push_buffer(stream_, buffer);
      continue;
    }
    Frame frame;
    frame.raw_id = arv_buffer_get_frame_id(buffer);
    frame.id = gige_ ? gige_ids_.extend(frame.raw_id) : frame.raw_id;
    frame.width = arv_buffer_get_image_width(buffer);
    frame.height = arv_buffer_get_image_height(buffer);
    frame.format = format->format;
    frame.bit_depth = format->bit_depth;
    gint x_padding = 0;
    gint y_padding = 0;
    arv_buffer_get_image_padding(buffer, &x_padding, &y_padding);
    frame.stride = static_cast<int>(min_stride(frame.format, frame.width)) + std::max(0, x_padding);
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
    if (device_ns != 0 && !host_time_stamps_) {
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
    counters_.dropped += drops_.add(frame.id);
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
  // With ExposureAuto on, the camera overrides ExposureTime (or refuses the write).
  const bool has_auto = arv_camera_is_exposure_auto_available(camera_, &error) != 0;
  throw_if_aravis_error(error, "ExposureAuto");
  if (has_auto) {
    arv_camera_set_exposure_time_auto(camera_, ARV_AUTO_OFF, &error);
    throw_if_aravis_error(error, "ExposureAuto off");
  }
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

std::vector<TriggerSource> AravisCamera::trigger_sources() const {
  return {TriggerSource::software, TriggerSource::line0, TriggerSource::line1, TriggerSource::line2,
          TriggerSource::line3};
}

void AravisCamera::set_trigger_input(const TriggerInput& input) {
  if (input.source == TriggerSource::software) {
    set_trigger_mode(TriggerMode::software);
    return;
  }
  trigger_line_ = "Line" + std::to_string(static_cast<int>(input.source) - static_cast<int>(TriggerSource::line0));
  set_trigger_mode(TriggerMode::line);
  if (input.activation == TriggerActivation::falling_edge) {
    GError* error = nullptr;
    arv_camera_set_string(camera_, "TriggerActivation", "FallingEdge", &error);
    throw_if_aravis_error(error, "trigger activation");
  }
}

void AravisCamera::software_trigger() {
  control_lost_->throw_if_lost();  // a trigger written to a camera that stopped answering goes nowhere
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

std::unique_ptr<FrameSource> make_aravis_camera(const AravisOptions& options, const HostClock& clock) {
  return std::make_unique<AravisCamera>(options, clock);
}

}  // namespace timerig::drivers::camera
