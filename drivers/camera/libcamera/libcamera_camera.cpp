#include "drivers/camera/libcamera/libcamera_camera.hpp"

#include <sys/mman.h>

#include <condition_variable>
#include <ctime>
#include <map>

#include <fmt/format.h>
#include <libcamera/libcamera.h>

#include "core/errors.hpp"
#include "drivers/camera/backends.hpp"

namespace timerig::drivers::camera {

namespace lc = libcamera;

namespace {
std::int64_t boottime_minus_monotonic_ns() {
  timespec boot{};
  timespec mono{};
  clock_gettime(CLOCK_BOOTTIME, &boot);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return (boot.tv_sec - mono.tv_sec) * 1000000000LL + (boot.tv_nsec - mono.tv_nsec);
}

PixelFormat from_libcamera(const lc::PixelFormat& f) {
  if (f == lc::formats::R8) {
    return PixelFormat::mono8;
  }
  if (f == lc::formats::YUYV) {
    return PixelFormat::yuyv;
  }
  return PixelFormat::other;
}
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
  std::map<const lc::FrameBuffer*, std::pair<void*, std::size_t>> maps;
  lc::ControlList controls;
  bool running = false;
  std::optional<Duration> last_exposure;
  std::optional<double> fps;

  std::mutex mutex;
  std::condition_variable ready_cv;
  std::deque<lc::Request*> completed;  // filled on libcamera's thread
  std::deque<lc::Request*> released;   // frames let go of by the application
  std::deque<Frame> queue;
  FrameCounters counters;

  void on_completed(lc::Request* request) {
    std::lock_guard lock(mutex);
    completed.push_back(request);
    ready_cv.notify_all();
  }
};

std::size_t LibcameraCamera::cameras_present() {
  lc::CameraManager manager;
  if (manager.start() != 0) {
    return 0;
  }
  const std::size_t n = manager.cameras().size();
  manager.stop();
  return n;
}

LibcameraCamera::LibcameraCamera(const std::string& camera_id, std::string model, const HostClock& clock)
    : impl_(std::make_unique<Impl>(clock)), id_(camera_id), model_(std::move(model)) {
  if (impl_->manager.start() != 0) {
    throw DeviceError("libcamera: the camera manager did not start");
  }
  const auto cameras = impl_->manager.cameras();
  if (cameras.empty()) {
    throw DeviceError("libcamera: no camera found (no pipeline handler matched a kernel device)");
  }
  impl_->camera = camera_id.empty() ? cameras.front() : impl_->manager.get(camera_id);
  if (!impl_->camera) {
    throw DeviceError(fmt::format("libcamera: no camera '{}'", camera_id));
  }
  id_ = impl_->camera->id();
  if (impl_->camera->acquire() != 0) {
    throw DeviceError(fmt::format("libcamera: camera '{}' is in use", id_));
  }
  impl_->config = impl_->camera->generateConfiguration({lc::StreamRole::Raw});
  if (!impl_->config || impl_->config->validate() == lc::CameraConfiguration::Invalid ||
      impl_->camera->configure(impl_->config.get()) != 0) {
    throw DeviceError(fmt::format("libcamera: camera '{}' refused its configuration", id_));
  }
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
    impl_->maps[buffer.get()] = {data, plane.length};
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
}

LibcameraCamera::~LibcameraCamera() {
  try {
    stop();
  } catch (const DeviceError&) {
    // Shutting down anyway.
  }
  impl_->queue.clear();
  for (const auto& [buffer, map] : impl_->maps) {
    munmap(map.first, map.second);
  }
  impl_->camera->requestCompleted.disconnect(impl_.get(), &Impl::on_completed);
  impl_->allocator.reset();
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
  for (auto& request : impl_->requests) {
    impl_->camera->queueRequest(request.get());
  }
}

void LibcameraCamera::stop() {
  if (!impl_->running) {
    return;
  }
  impl_->running = false;
  if (impl_->camera->stop() != 0) {
    throw DeviceError(fmt::format("libcamera: camera '{}' did not stop", id_));
  }
}

void LibcameraCamera::pump(Duration max_wait) {
  std::deque<lc::Request*> done;
  std::deque<lc::Request*> requeue;
  {
    std::unique_lock lock(impl_->mutex);
    impl_->ready_cv.wait_for(lock, std::chrono::nanoseconds(max_wait.count()),
                             [this] { return !impl_->completed.empty(); });
    done.swap(impl_->completed);
    requeue.swap(impl_->released);
  }
  for (lc::Request* request : requeue) {
    if (impl_->running) {
      request->reuse(lc::Request::ReuseBuffers);
      request->controls().merge(impl_->controls);
      impl_->camera->queueRequest(request);
    }
  }
  for (lc::Request* request : done) {
    if (request->status() == lc::Request::RequestCancelled) {
      ++impl_->counters.failed;
      continue;
    }
    const lc::FrameBuffer* buffer = request->buffers().begin()->second;
    const auto& cfg = impl_->config->at(0);
    Frame frame;
    frame.arrival = impl_->clock.now();
    frame.raw_id = buffer->metadata().sequence;
    frame.id = frame.raw_id;
    frame.width = static_cast<int>(cfg.size.width);
    frame.height = static_cast<int>(cfg.size.height);
    frame.stride = static_cast<int>(cfg.stride);
    frame.format = from_libcamera(cfg.pixelFormat);
    const auto& map = impl_->maps.at(buffer);
    frame.data = static_cast<const std::uint8_t*>(map.first);
    frame.size = map.second;
    frame.incomplete = buffer->metadata().status != lc::FrameMetadata::FrameSuccess;
    const auto& meta = request->metadata();
    if (const auto ts = meta.get(lc::controls::SensorTimestamp)) {
      frame.driver_stamp = HostTime::from_ns(*ts - boottime_minus_monotonic_ns());
      frame.stamp_meaning = StampMeaning::start_of_exposure;
    }
    if (const auto exposure = meta.get(lc::controls::ExposureTime)) {
      frame.exposure = microseconds(*exposure);
      impl_->last_exposure = frame.exposure;
    }
    if (const auto gain = meta.get(lc::controls::AnalogueGain)) {
      frame.gain = *gain;
    }
    Impl* impl = impl_.get();
    frame.owner = std::shared_ptr<const void>(frame.data, [impl, request](const void*) {
      std::lock_guard lock(impl->mutex);
      impl->released.push_back(request);
    });
    ++impl_->counters.delivered;
    impl_->counters.incomplete += frame.incomplete ? 1 : 0;
    impl_->queue.push_back(std::move(frame));
  }
}

std::vector<Frame> LibcameraCamera::take_frames() {
  std::vector<Frame> out(std::make_move_iterator(impl_->queue.begin()), std::make_move_iterator(impl_->queue.end()));
  impl_->queue.clear();
  return out;
}

FrameCounters LibcameraCamera::counters() const { return impl_->counters; }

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

std::unique_ptr<FrameSource> make_libcamera_camera(const std::string& camera_id, const std::string& model,
                                                   const HostClock& clock) {
  return std::make_unique<LibcameraCamera>(camera_id, model, clock);
}

}  // namespace timerig::drivers::camera
