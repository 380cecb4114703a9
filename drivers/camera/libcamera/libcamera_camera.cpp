#include "drivers/camera/libcamera/libcamera_camera.hpp"

#include <sys/mman.h>

#include <condition_variable>
#include <cstring>
#include <ctime>
#include <map>
#include <set>

#include <fmt/format.h>
#include <libcamera/libcamera.h>
#include <spdlog/spdlog.h>

#include "core/errors.hpp"
#include "drivers/camera/backends.hpp"
#include "drivers/camera/frame_id_unwrapper.hpp"
#include "drivers/camera/libcamera/libcamera_stamps.hpp"

namespace timerig::drivers::camera {

namespace lc = libcamera;

namespace {
std::int64_t clock_ns(clockid_t id) {
  timespec t{};
  clock_gettime(id, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

struct LcCode {
  lc::PixelFormat native;
  PixelFormat format;
  int bit_depth;
};

const std::vector<LcCode>& lc_codes() {
  namespace f = lc::formats;
  static const std::vector<LcCode> codes = {
      {f::R8, PixelFormat::mono8, 8},
      {f::R12, PixelFormat::mono16, 12},
      {f::R10, PixelFormat::mono16, 10},
      {f::YUYV, PixelFormat::yuyv, 8},
      {f::UYVY, PixelFormat::uyvy, 8},
      {f::NV12, PixelFormat::nv12, 8},
      {f::YUV420, PixelFormat::yu12, 8},
      {f::MJPEG, PixelFormat::mjpeg, 8},
      {f::SRGGB8, PixelFormat::bayer_rggb8, 8},
      {f::SGRBG8, PixelFormat::bayer_grbg8, 8},
      {f::SGBRG8, PixelFormat::bayer_gbrg8, 8},
      {f::SBGGR8, PixelFormat::bayer_bggr8, 8},
      {f::SRGGB10, PixelFormat::bayer_rggb10, 10},
      {f::SRGGB12, PixelFormat::bayer_rggb12, 12},
      {f::SRGGB10_CSI2P, PixelFormat::bayer_rggb10p, 10},
  };
  return codes;
}

std::optional<LcCode> from_libcamera(const lc::PixelFormat& native) {
  for (const auto& c : lc_codes()) {
    if (c.native == native) {
      return c;
    }
  }
  return std::nullopt;
}

/// Sensor formats come raw from the sensor; YUV and MJPEG from a processing pipeline.
lc::StreamRole role_for(std::optional<PixelFormat> format) {
  if (format && (is_bayer(*format) || *format == PixelFormat::mono8 || *format == PixelFormat::mono16)) {
    return lc::StreamRole::Raw;
  }
  return lc::StreamRole::VideoRecording;
}

std::string names(const std::vector<lc::PixelFormat>& formats) {
  std::string out;
  for (const auto& f : formats) {
    out += (out.empty() ? "" : ", ") + f.toString();
  }
  return out.empty() ? "none" : out;
}

/// The stream's mappings, shared with the frames so that one released after the camera is safe.
struct Mappings {
  std::map<const lc::FrameBuffer*, std::pair<void*, std::size_t>> maps;
  ~Mappings() {
    for (const auto& [buffer, map] : maps) {
      munmap(map.first, map.second);
    }
  }
};

/// Requests whose frames the application let go of; closed when the camera goes.
struct Returns {
  std::mutex mutex;
  std::deque<lc::Request*> released;
  bool open = true;
};
}  // namespace

struct LibcameraCamera::Impl {
  explicit Impl(const HostClock& c) : clock(c) {}
  const HostClock& clock;
  lc::CameraManager manager;
  std::shared_ptr<lc::Camera> camera;
  std::unique_ptr<lc::CameraConfiguration> config;
  std::unique_ptr<lc::FrameBufferAllocator> allocator;
  lc::Stream* stream = nullptr;
  std::vector<std::unique_ptr<lc::Request>> requests;
  std::shared_ptr<Mappings> maps = std::make_shared<Mappings>();
  std::shared_ptr<Returns> returns = std::make_shared<Returns>();
  std::set<const lc::Request*> held;  // a frame refers to the request's buffer
  lc::ControlList controls;
  bool running = false;
  std::string id;
  LcCode code{lc::formats::R8, PixelFormat::mono8, 8};
  StreamSettings settings;
  std::optional<SensorClock> sensor_clock;
  DropCounter drops;
  std::uint64_t id_base = 0;  // libcamera numbers each stream from 0; frame ids go on across restarts
  std::uint64_t next_id = 0;
  std::optional<Duration> last_exposure;
  std::optional<double> fps;

  std::mutex mutex;
  std::condition_variable ready_cv;
  std::deque<lc::Request*> completed;  // filled on libcamera's thread
  std::deque<Frame> queue;
  FrameCounters counters;

  void on_completed(lc::Request* request) {
    std::lock_guard lock(mutex);
    completed.push_back(request);
    ready_cv.notify_all();
  }

  void queue_request(lc::Request* request) {
    request->reuse(lc::Request::ReuseBuffers);
    request->controls().merge(controls);
    if (const int e = camera->queueRequest(request); e != 0) {
      throw DeviceError(fmt::format("libcamera: camera '{}': queueRequest: {}", id, std::strerror(-e)), e == -ENODEV);
    }
  }

  void configure(const StreamRequest& request);
  Frame make_frame(lc::Request* request);
};

void LibcameraCamera::Impl::configure(const StreamRequest& request) {
  config = camera->generateConfiguration({role_for(request.pixel_format)});
  if (!config || config->empty()) {
    throw DeviceError(fmt::format("libcamera: camera '{}' has no stream for that role", id));
  }
  lc::StreamConfiguration& cfg = config->at(0);
  if (request.width && request.height) {
    cfg.size = lc::Size(static_cast<unsigned>(*request.width), static_cast<unsigned>(*request.height));
  }
  if (request.pixel_format) {
    const lc::Size size = cfg.size;
    bool found = false;
    for (const auto& candidate : lc_codes()) {
      if (candidate.format != *request.pixel_format) {
        continue;
      }
      cfg.pixelFormat = candidate.native;
      cfg.size = size;
      if (config->validate() != lc::CameraConfiguration::Invalid && cfg.pixelFormat == candidate.native) {
        found = true;
        break;
      }
    }
    if (!found) {
      throw DeviceError(fmt::format("libcamera: camera '{}' cannot deliver pixel_format {}; its stream offers {}", id,
                                    to_string(*request.pixel_format), names(cfg.formats().pixelformats())));
    }
  } else if (config->validate() == lc::CameraConfiguration::Invalid) {
    throw DeviceError(fmt::format("libcamera: camera '{}' refused its default configuration", id));
  }
  const auto chosen = from_libcamera(cfg.pixelFormat);
  if (!chosen) {
    std::vector<lc::PixelFormat> readable;
    for (const auto& f : cfg.formats().pixelformats()) {
      if (from_libcamera(f)) {
        readable.push_back(f);
      }
    }
    throw DeviceError(fmt::format(
        "libcamera: camera '{}' delivers {}, a format timerig cannot read; set camera.pixel_format to one of its "
        "formats timerig reads: {}",
        id, cfg.pixelFormat.toString(), names(readable)));
  }
  if (camera->configure(config.get()) != 0) {
    throw DeviceError(fmt::format("libcamera: camera '{}' refused its configuration {}", id, cfg.toString()));
  }
  if (request.width && request.height &&
      (static_cast<int>(cfg.size.width) != *request.width || static_cast<int>(cfg.size.height) != *request.height)) {
    spdlog::warn("libcamera: camera '{}': asked for {}x{}, it chose {}", id, *request.width, *request.height,
                 cfg.size.toString());
  }
  code = *chosen;
  settings.pixel_format = code.format;
  settings.device_format = cfg.pixelFormat.toString();
  settings.width = static_cast<int>(cfg.size.width);
  settings.height = static_cast<int>(cfg.size.height);
  settings.stride = code.format == PixelFormat::mjpeg ? 0 : static_cast<int>(cfg.stride);
  settings.bit_depth = code.bit_depth;
}

std::size_t LibcameraCamera::cameras_present() {
  lc::CameraManager manager;
  if (manager.start() != 0) {
    return 0;
  }
  const std::size_t n = manager.cameras().size();
  manager.stop();
  return n;
}

LibcameraCamera::LibcameraCamera(LibcameraOptions options, const HostClock& clock)
    : impl_(std::make_unique<Impl>(clock)), id_(options.camera_id), model_(options.model) {
  if (impl_->manager.start() != 0) {
    throw DeviceError("libcamera: the camera manager did not start");
  }
  const auto cameras = impl_->manager.cameras();
  if (cameras.empty()) {
    throw DeviceError("libcamera: no camera found (no pipeline handler matched a kernel device)");
  }
  impl_->camera = id_.empty() ? cameras.front() : impl_->manager.get(id_);
  if (!impl_->camera) {
    throw DeviceError(fmt::format("libcamera: no camera '{}'", id_));
  }
  id_ = impl_->camera->id();
  impl_->id = id_;
  if (impl_->camera->acquire() != 0) {
    throw DeviceError(fmt::format("libcamera: camera '{}' is in use", id_));
  }
  impl_->configure(options.stream);
  impl_->stream = impl_->config->at(0).stream();
  impl_->allocator = std::make_unique<lc::FrameBufferAllocator>(impl_->camera);
  if (impl_->allocator->allocate(impl_->stream) < 0) {
    throw DeviceError(fmt::format("libcamera: cannot allocate buffers for '{}'", id_));
  }
  for (const auto& buffer : impl_->allocator->buffers(impl_->stream)) {
    const auto& plane = buffer->planes().front();
    void* data = mmap(nullptr, plane.length, PROT_READ, MAP_SHARED, plane.fd.get(), plane.offset);
    if (data == MAP_FAILED) {
      throw DeviceError(fmt::format("libcamera: cannot map a buffer of '{}'", id_));
    }
    impl_->maps->maps[buffer.get()] = {data, plane.length};
    auto request = impl_->camera->createRequest();
    if (!request || request->addBuffer(impl_->stream, buffer.get()) != 0) {
      throw DeviceError(fmt::format("libcamera: cannot build a request for '{}'", id_));
    }
    impl_->requests.push_back(std::move(request));
  }
  impl_->camera->requestCompleted.connect(impl_.get(), &Impl::on_completed);
  if (model_.empty() || model_ == "libcamera") {
    model_ = id_;
  }
  if (options.stream.fps) {
    set_frame_rate(*options.stream.fps);
  }
  if (options.stream.exposure) {
    set_exposure(*options.stream.exposure);
  }
}

LibcameraCamera::~LibcameraCamera() {
  try {
    stop();
  } catch (const DeviceError&) {
    // Shutting down anyway.
  }
  {
    std::lock_guard lock(impl_->returns->mutex);
    impl_->returns->open = false;  // frames released from now on hand nothing back
  }
  impl_->queue.clear();
  impl_->camera->requestCompleted.disconnect(impl_.get(), &Impl::on_completed);
  impl_->requests.clear();
  impl_->allocator.reset();  // the mappings stay with the frames that still hold them
  impl_->camera->release();
  impl_->camera.reset();
  impl_->manager.stop();
}

void LibcameraCamera::start() {
  if (impl_->running) {
    return;
  }
  if (impl_->camera->start(&impl_->controls) != 0) {
    throw DeviceError(fmt::format("libcamera: camera '{}' did not start", id_));
  }
  impl_->running = true;
  impl_->sensor_clock.reset();
  impl_->drops.restart();
  {
    // Requests cancelled by the last stop() are queued again below.
    std::lock_guard lock(impl_->mutex);
    impl_->completed.clear();
  }
  {
    std::lock_guard lock(impl_->returns->mutex);
    for (const lc::Request* r : impl_->returns->released) {
      impl_->held.erase(r);
    }
    impl_->returns->released.clear();
  }
  for (auto& request : impl_->requests) {
    if (impl_->held.count(request.get()) == 0) {
      impl_->queue_request(request.get());
    }
  }
}

void LibcameraCamera::stop() {
  if (!impl_->running) {
    return;
  }
  impl_->running = false;
  impl_->id_base = impl_->next_id;
  if (impl_->camera->stop() != 0) {
    throw DeviceError(fmt::format("libcamera: camera '{}' did not stop", id_));
  }
}

Frame LibcameraCamera::Impl::make_frame(lc::Request* request) {
  const lc::FrameBuffer* buffer = request->buffers().begin()->second;
  Frame frame;
  frame.arrival = clock.now();
  frame.raw_id = buffer->metadata().sequence;
  frame.id = id_base + frame.raw_id;
  next_id = std::max(next_id, frame.id + 1);
  frame.width = settings.width;
  frame.height = settings.height;
  frame.stride = settings.stride;
  frame.format = code.format;
  frame.bit_depth = code.bit_depth;
  const auto& map = maps->maps.at(buffer);
  frame.data = static_cast<const std::uint8_t*>(map.first);
  const auto& planes = buffer->metadata().planes();
  frame.size = planes.empty() ? map.second : std::min<std::size_t>(planes[0].bytesused, map.second);
  frame.incomplete = buffer->metadata().status != lc::FrameMetadata::FrameSuccess;
  const auto& meta = request->metadata();
  if (const auto ts = meta.get(lc::controls::SensorTimestamp)) {
    const std::int64_t mono = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t boot = clock_ns(CLOCK_BOOTTIME);
    if (!sensor_clock) {
      sensor_clock = sensor_timestamp_clock(*ts, mono, boot);
    }
    frame.driver_stamp = sensor_timestamp_to_host(*ts, *sensor_clock, boot - mono);
    frame.stamp_meaning = StampMeaning::unknown;  // the V4L2 buffer stamp: an instant each driver picks
  }
  if (const auto exposure = meta.get(lc::controls::ExposureTime)) {
    frame.exposure = microseconds(*exposure);
    last_exposure = frame.exposure;
  }
  if (const auto gain = meta.get(lc::controls::AnalogueGain)) {
    frame.gain = *gain;
  }
  if (const auto duration = meta.get(lc::controls::FrameDuration); duration && *duration > 0) {
    settings.fps = 1e6 / static_cast<double>(*duration);
  }
  held.insert(request);
  std::shared_ptr<Returns> back = returns;
  std::shared_ptr<Mappings> keep = maps;
  frame.owner = std::shared_ptr<const void>(frame.data, [back, keep, request](const void*) {
    std::lock_guard lock(back->mutex);
    if (back->open) {
      back->released.push_back(request);
    }
  });
  return frame;
}

void LibcameraCamera::pump(Duration max_wait) {
  std::deque<lc::Request*> done;
  {
    std::unique_lock lock(impl_->mutex);
    impl_->ready_cv.wait_for(lock, std::chrono::nanoseconds(max_wait.count()),
                             [this] { return !impl_->completed.empty(); });
    done.swap(impl_->completed);
  }
  std::deque<lc::Request*> requeue;
  {
    std::lock_guard lock(impl_->returns->mutex);
    requeue.swap(impl_->returns->released);
  }
  for (lc::Request* request : requeue) {
    impl_->held.erase(request);
    if (impl_->running) {
      impl_->queue_request(request);  // stopped: the next start() queues it
    }
  }
  for (lc::Request* request : done) {
    if (request->status() == lc::Request::RequestCancelled) {
      if (impl_->running) {
        ++impl_->counters.failed;
        impl_->queue_request(request);
      }
      continue;  // cancelled by stop(): start() queues it again
    }
    Frame frame = impl_->make_frame(request);
    ++impl_->counters.delivered;
    impl_->counters.incomplete += frame.incomplete ? 1 : 0;
    impl_->counters.dropped += impl_->drops.add(frame.id);
    impl_->queue.push_back(std::move(frame));
  }
}

std::vector<Frame> LibcameraCamera::take_frames() {
  std::vector<Frame> out(std::make_move_iterator(impl_->queue.begin()), std::make_move_iterator(impl_->queue.end()));
  impl_->queue.clear();
  return out;
}

FrameCounters LibcameraCamera::counters() const { return impl_->counters; }

std::optional<StreamSettings> LibcameraCamera::settings() const {
  StreamSettings s = impl_->settings;
  s.exposure = impl_->last_exposure;
  if (!s.fps) {
    s.fps = impl_->fps;
  }
  return s;
}

void LibcameraCamera::set_exposure(Duration exposure) {
  impl_->controls.set(lc::controls::AeEnable, false);
  impl_->controls.set(lc::controls::ExposureTime, static_cast<std::int32_t>(to_microseconds(exposure)));
}

void LibcameraCamera::set_gain(double gain) {
  impl_->controls.set(lc::controls::AnalogueGain, static_cast<float>(gain));
}

void LibcameraCamera::set_frame_rate(double fps) {
  const auto us = static_cast<std::int64_t>(1e6 / fps);
  impl_->controls.set(lc::controls::FrameDurationLimits, lc::Span<const std::int64_t, 2>({us, us}));
  impl_->fps = fps;
}

void LibcameraCamera::set_trigger_mode(TriggerMode mode) {
  if (mode != TriggerMode::free_run) {
    throw DeviceError("libcamera: no trigger control in libcamera 0.0.3; only free run");
  }
}

void LibcameraCamera::software_trigger() { throw DeviceError("libcamera: no software trigger"); }

void LibcameraCamera::set_roi(const Roi& roi) {
  impl_->controls.set(lc::controls::ScalerCrop,
                      lc::Rectangle(roi.x, roi.y, static_cast<unsigned>(roi.width), static_cast<unsigned>(roi.height)));
}

std::optional<Duration> LibcameraCamera::exposure() const { return impl_->last_exposure; }
std::optional<double> LibcameraCamera::frame_rate() const { return impl_->fps; }

std::unique_ptr<FrameSource> make_libcamera_camera(const LibcameraOptions& options, const HostClock& clock) {
  return std::make_unique<LibcameraCamera>(options, clock);
}

}  // namespace timerig::drivers::camera
