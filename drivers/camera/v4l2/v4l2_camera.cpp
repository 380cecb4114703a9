#include "drivers/camera/v4l2/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/camera/backends.hpp"
#include "drivers/camera/v4l2/v4l2_stamps.hpp"

namespace timerig::drivers::camera {

namespace {
int xioctl(int fd, unsigned long request, void* arg) {
  int r = 0;
  do {
    r = ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

[[noreturn]] void fail(const std::string& device, const char* what) {
  throw DeviceError(fmt::format("v4l2 {}: {}: {}", device, what, std::strerror(errno)), errno == ENODEV);
}
}  // namespace

V4l2Camera::Shared::~Shared() {
  for (const auto& m : maps) {
    munmap(m.start, m.length);
  }
  if (fd >= 0) {
    close(fd);
  }
}

V4l2Camera::V4l2Camera(std::string device, std::string model, int buffers, const HostClock& clock)
    : device_(std::move(device)),
      model_(std::move(model)),
      buffers_(buffers),
      clock_(clock),
      shared_(std::make_shared<Shared>()) {
  shared_->fd = open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (shared_->fd < 0) {
    fail(device_, "open");
  }
  v4l2_capability cap{};
  if (xioctl(shared_->fd, VIDIOC_QUERYCAP, &cap) < 0) {
    fail(device_, "VIDIOC_QUERYCAP");
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    throw DeviceError(fmt::format("v4l2 {}: not a streaming capture device", device_));
  }
  if (model_.empty() || model_ == "v4l2") {
    model_ = reinterpret_cast<const char*>(cap.card);
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(shared_->fd, VIDIOC_G_FMT, &fmt) < 0) {
    fail(device_, "VIDIOC_G_FMT");
  }
  width_ = static_cast<int>(fmt.fmt.pix.width);
  height_ = static_cast<int>(fmt.fmt.pix.height);
  stride_ = static_cast<int>(fmt.fmt.pix.bytesperline);
  format_ = v4l2_pixel_format(fmt.fmt.pix.pixelformat);
}

V4l2Camera::~V4l2Camera() {
  try {
    stop();
  } catch (const DeviceError&) {
    // The device may already be gone; the mappings are released with the last frame.
  }
}

void V4l2Camera::map_buffers() {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(buffers_);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(shared_->fd, VIDIOC_REQBUFS, &req) < 0) {
    fail(device_, "VIDIOC_REQBUFS");
  }
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(shared_->fd, VIDIOC_QUERYBUF, &buf) < 0) {
      fail(device_, "VIDIOC_QUERYBUF");
    }
    void* start = mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, shared_->fd, buf.m.offset);
    if (start == MAP_FAILED) {
      fail(device_, "mmap");
    }
    shared_->maps.push_back({start, buf.length});
    if (xioctl(shared_->fd, VIDIOC_QBUF, &buf) < 0) {
      fail(device_, "VIDIOC_QBUF");
    }
  }
}

void V4l2Camera::start() {
  if (shared_->streaming) {
    return;
  }
  if (shared_->maps.empty()) {
    map_buffers();
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(shared_->fd, VIDIOC_STREAMON, &type) < 0) {
    fail(device_, "VIDIOC_STREAMON");
  }
  shared_->streaming = true;
}

void V4l2Camera::stop() {
  if (!shared_->streaming) {
    return;
  }
  shared_->streaming = false;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(shared_->fd, VIDIOC_STREAMOFF, &type) < 0) {
    fail(device_, "VIDIOC_STREAMOFF");
  }
}

void V4l2Camera::pump(Duration max_wait) {
  if (!shared_->streaming) {
    return;
  }
  pollfd pfd{shared_->fd, POLLIN, 0};
  const int timeout_ms = static_cast<int>(std::max<std::int64_t>(0, max_wait.count() / 1000000));
  const int ready = poll(&pfd, 1, timeout_ms);
  if (ready < 0 && errno != EINTR) {
    fail(device_, "poll");
  }
  if ((pfd.revents & POLLERR) != 0) {
    throw DeviceError(fmt::format("v4l2 {}: device error while streaming", device_), true);
  }
  for (;;) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(shared_->fd, VIDIOC_DQBUF, &buf) < 0) {
      if (errno == EAGAIN) {
        return;
      }
      fail(device_, "VIDIOC_DQBUF");
    }
    Frame frame;
    frame.arrival = clock_.now();
    frame.raw_id = buf.sequence;
    frame.id = sequence_.extend(buf.sequence);
    frame.width = width_;
    frame.height = height_;
    frame.stride = stride_;
    frame.format = format_;
    frame.data = static_cast<const std::uint8_t*>(shared_->maps.at(buf.index).start);
    frame.size = buf.bytesused;
    frame.incomplete = (buf.flags & V4L2_BUF_FLAG_ERROR) != 0;
    if (const auto stamp = v4l2_host_stamp(buf.flags, buf.timestamp)) {
      frame.driver_stamp = stamp;
      frame.stamp_meaning = v4l2_stamp_meaning(buf.flags);
    } else {
      frame.driver_stamp = frame.arrival;
      frame.stamp_meaning = StampMeaning::buffer_dequeued;
    }
    auto shared = shared_;
    const std::uint32_t index = buf.index;
    frame.owner = std::shared_ptr<const void>(frame.data, [shared, index](const void*) {
      if (!shared->streaming) {
        return;  // STREAMOFF returned every buffer to the driver's ownership already
      }
      v4l2_buffer back{};
      back.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      back.memory = V4L2_MEMORY_MMAP;
      back.index = index;
      xioctl(shared->fd, VIDIOC_QBUF, &back);
    });
    ++counters_.delivered;
    counters_.incomplete += frame.incomplete ? 1 : 0;
    queue_.push_back(std::move(frame));
  }
}

std::vector<Frame> V4l2Camera::take_frames() {
  std::vector<Frame> out(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
  queue_.clear();
  return out;
}

void V4l2Camera::set_control(std::uint32_t id, std::int32_t value, const char* what) {
  v4l2_control ctrl{id, value};
  if (xioctl(shared_->fd, VIDIOC_S_CTRL, &ctrl) < 0) {
    fail(device_, what);
  }
}

void V4l2Camera::set_exposure(Duration exposure) {
  set_control(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "V4L2_CID_EXPOSURE_AUTO");
  // V4L2_CID_EXPOSURE_ABSOLUTE counts 100 us units.
  set_control(V4L2_CID_EXPOSURE_ABSOLUTE, static_cast<std::int32_t>(std::llround(to_microseconds(exposure) / 100.0)),
              "V4L2_CID_EXPOSURE_ABSOLUTE");
}

void V4l2Camera::set_gain(double gain) {
  set_control(V4L2_CID_GAIN, static_cast<std::int32_t>(std::llround(gain)), "V4L2_CID_GAIN");
}

void V4l2Camera::set_frame_rate(double fps) {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::llround(fps * 1000.0));
  if (xioctl(shared_->fd, VIDIOC_S_PARM, &parm) < 0) {
    fail(device_, "VIDIOC_S_PARM");
  }
}

void V4l2Camera::set_trigger_mode(TriggerMode mode) {
  if (mode != TriggerMode::free_run) {
    throw DeviceError(fmt::format("v4l2 {}: V4L2 has no standard trigger control; only free run", device_));
  }
}

void V4l2Camera::software_trigger() { throw DeviceError(fmt::format("v4l2 {}: no software trigger in V4L2", device_)); }

void V4l2Camera::set_roi(const Roi& roi) {
  v4l2_selection sel{};
  sel.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  sel.target = V4L2_SEL_TGT_CROP;
  sel.r = {roi.x, roi.y, static_cast<std::uint32_t>(roi.width), static_cast<std::uint32_t>(roi.height)};
  if (xioctl(shared_->fd, VIDIOC_S_SELECTION, &sel) < 0) {
    fail(device_, "VIDIOC_S_SELECTION");
  }
}

std::optional<Duration> V4l2Camera::exposure() const {
  v4l2_control ctrl{V4L2_CID_EXPOSURE_ABSOLUTE, 0};
  if (xioctl(shared_->fd, VIDIOC_G_CTRL, &ctrl) < 0) {
    return std::nullopt;
  }
  return microseconds(static_cast<std::int64_t>(ctrl.value) * 100);
}

std::optional<double> V4l2Camera::frame_rate() const {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(shared_->fd, VIDIOC_G_PARM, &parm) < 0 || parm.parm.capture.timeperframe.numerator == 0) {
    return std::nullopt;
  }
  return static_cast<double>(parm.parm.capture.timeperframe.denominator) / parm.parm.capture.timeperframe.numerator;
}

std::unique_ptr<FrameSource> make_v4l2_camera(const std::string& device, const std::string& model, int buffers,
                                              const HostClock& clock) {
  return std::make_unique<V4l2Camera>(device, model, buffers, clock);
}

}  // namespace timerig::drivers::camera
