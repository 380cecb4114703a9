#include "drivers/camera/v4l2/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/errors.hpp"
#include "drivers/camera/backends.hpp"
#include "drivers/camera/v4l2/v4l2_formats.hpp"
#include "drivers/camera/v4l2/v4l2_ioctl.hpp"
#include "drivers/camera/v4l2/v4l2_stamps.hpp"

namespace timerig::drivers::camera {

namespace {

std::string fourcc_list(const std::vector<std::uint32_t>& codes) {
  std::string out;
  for (const auto c : codes) {
    out += (out.empty() ? "" : ", ") + fourcc_name(c);
  }
  return out.empty() ? "none" : out;
}

/// The formats timerig reads among the device's codes, by name.
std::string readable_names(const std::vector<std::uint32_t>& codes) {
  std::vector<PixelFormat> names;
  for (const auto c : codes) {
    if (const auto code = from_v4l2_fourcc(c)) {
      if (std::find(names.begin(), names.end(), code->format) == names.end()) {
        names.push_back(code->format);
      }
    }
  }
  return names.empty() ? "none of them" : pixel_format_names(names);
}
}  // namespace

V4l2Camera::Shared::~Shared() {
  for (const auto& b : buffers) {
    for (const auto& p : b.planes) {
      munmap(p.start, p.length);
    }
  }
  if (fd >= 0) {
    close(fd);
  }
}

bool V4l2Camera::Shared::queue(std::uint32_t index) {
  std::array<v4l2_plane, VIDEO_MAX_PLANES> planes{};
  v4l2_buffer buf{};
  buf.type = type;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = index;
  if (type == V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE) {
    buf.m.planes = planes.data();
    buf.length = static_cast<std::uint32_t>(buffers.at(index).planes.size());
  }
  if (xioctl(fd, VIDIOC_QBUF, &buf) < 0) {
    return false;
  }
  buffers.at(index).queued = true;
  return true;
}

void V4l2Camera::fail(const char* what) const {
  throw DeviceError(fmt::format("v4l2 {}: {}: {}", options_.device, what, std::strerror(errno)), errno == ENODEV);
}

V4l2Camera::V4l2Camera(V4l2Options options, const HostClock& clock)
    : options_(std::move(options)), model_(options_.model), clock_(clock), shared_(std::make_shared<Shared>()) {
  shared_->fd = open(options_.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (shared_->fd < 0) {
    fail("open");
  }
  v4l2_capability cap{};
  if (xioctl(shared_->fd, VIDIOC_QUERYCAP, &cap) < 0) {
    fail("VIDIOC_QUERYCAP");
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_STREAMING) == 0 || (caps & (V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_VIDEO_CAPTURE_MPLANE)) == 0) {
    throw DeviceError(fmt::format("v4l2 {}: not a streaming capture device", options_.device));
  }
  multiplanar_ = (caps & V4L2_CAP_VIDEO_CAPTURE) == 0;
  shared_->type = multiplanar_ ? V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE : V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (model_.empty() || model_ == "v4l2") {
    model_ = reinterpret_cast<const char*>(cap.card);
  }
  choose_format(options_.stream);
  if (options_.stream.fps) {
    set_frame_rate(*options_.stream.fps);
  } else {
    settings_.fps = frame_rate();
  }
  if (!options_.subdevice.empty()) {
    sensor_ = std::make_unique<V4l2SensorExposure>(options_.subdevice);
  }
  if (options_.stream.exposure) {
    set_exposure(*options_.stream.exposure);
  }
}

V4l2Camera::~V4l2Camera() {
  try {
    stop();
  } catch (const DeviceError&) {
    // The device may already be gone; the mappings are released with the last frame.
  }
}

void V4l2Camera::choose_format(const StreamRequest& request) {
  std::vector<std::uint32_t> listed;
  for (std::uint32_t i = 0;; ++i) {
    v4l2_fmtdesc desc{};
    desc.index = i;
    desc.type = shared_->type;
    if (xioctl(shared_->fd, VIDIOC_ENUM_FMT, &desc) < 0) {
      break;
    }
    listed.push_back(desc.pixelformat);
  }
  v4l2_format current{};
  current.type = shared_->type;
  if (xioctl(shared_->fd, VIDIOC_G_FMT, &current) < 0) {
    fail("VIDIOC_G_FMT");
  }
  const std::uint32_t current_fourcc = multiplanar_ ? current.fmt.pix_mp.pixelformat : current.fmt.pix.pixelformat;
  const std::uint32_t width = multiplanar_ ? current.fmt.pix_mp.width : current.fmt.pix.width;
  const std::uint32_t height = multiplanar_ ? current.fmt.pix_mp.height : current.fmt.pix.height;
  std::uint32_t want = current_fourcc;
  if (request.pixel_format) {
    std::vector<std::uint32_t> codes;
    for (const auto& code : v4l2_codes(*request.pixel_format)) {
      codes.push_back(code.fourcc);
    }
    const auto it = std::find_first_of(codes.begin(), codes.end(), listed.begin(), listed.end());
    if (it == codes.end()) {
      throw DeviceError(fmt::format(
          "v4l2 {}: pixel_format {} is {} in V4L2, which the device does not offer; it lists {} (timerig reads {})",
          options_.device, to_string(*request.pixel_format), fourcc_list(codes), fourcc_list(listed),
          readable_names(listed)));
    }
    want = *it;
  } else if (!from_v4l2_fourcc(current_fourcc)) {
    throw DeviceError(fmt::format(
        "v4l2 {}: the device delivers {}, a format timerig cannot read; set camera.pixel_format to one it also "
        "offers that timerig reads: {} (timerig reads {})",
        options_.device, fourcc_name(current_fourcc), readable_names(listed), pixel_format_names()));
  }
  set_format(want, request.width ? static_cast<std::uint32_t>(*request.width) : width,
             request.height ? static_cast<std::uint32_t>(*request.height) : height);
  if ((request.width && *request.width != width_) || (request.height && *request.height != height_)) {
    spdlog::warn("v4l2 {}: asked for {}x{}, the driver chose {}x{}", options_.device, request.width.value_or(width_),
                 request.height.value_or(height_), width_, height_);
  }
}

void V4l2Camera::set_format(std::uint32_t fourcc, std::uint32_t width, std::uint32_t height) {
  v4l2_format f{};
  f.type = shared_->type;
  if (multiplanar_) {
    f.fmt.pix_mp.width = width;
    f.fmt.pix_mp.height = height;
    f.fmt.pix_mp.pixelformat = fourcc;
    f.fmt.pix_mp.field = V4L2_FIELD_NONE;
  } else {
    f.fmt.pix.width = width;
    f.fmt.pix.height = height;
    f.fmt.pix.pixelformat = fourcc;
    f.fmt.pix.field = V4L2_FIELD_NONE;
  }
  if (xioctl(shared_->fd, VIDIOC_S_FMT, &f) < 0) {
    fail("VIDIOC_S_FMT");
  }
  read_format();
  if (fourcc_ != fourcc) {
    throw DeviceError(fmt::format("v4l2 {}: asked for {}, the driver set {}", options_.device, fourcc_name(fourcc),
                                  fourcc_name(fourcc_)));
  }
}

void V4l2Camera::read_format() {
  v4l2_format f{};
  f.type = shared_->type;
  if (xioctl(shared_->fd, VIDIOC_G_FMT, &f) < 0) {
    fail("VIDIOC_G_FMT");
  }
  if (multiplanar_) {
    fourcc_ = f.fmt.pix_mp.pixelformat;
    width_ = static_cast<int>(f.fmt.pix_mp.width);
    height_ = static_cast<int>(f.fmt.pix_mp.height);
    stride_ = static_cast<int>(f.fmt.pix_mp.plane_fmt[0].bytesperline);
    planes_ = std::max<int>(1, f.fmt.pix_mp.num_planes);
  } else {
    fourcc_ = f.fmt.pix.pixelformat;
    width_ = static_cast<int>(f.fmt.pix.width);
    height_ = static_cast<int>(f.fmt.pix.height);
    stride_ = static_cast<int>(f.fmt.pix.bytesperline);
    planes_ = 1;
  }
  const auto code = from_v4l2_fourcc(fourcc_);
  if (!code) {
    throw DeviceError(
        fmt::format("v4l2 {}: the driver set {}, a format timerig cannot read", options_.device, fourcc_name(fourcc_)));
  }
  format_ = code->format;
  bit_depth_ = code->bit_depth;
  if (format_ == PixelFormat::mjpeg) {
    stride_ = 0;
  } else if (static_cast<std::size_t>(stride_) < min_stride(format_, width_)) {
    throw DeviceError(fmt::format("v4l2 {}: the driver reports {} bytes per line for {} {}x{}, short of {}",
                                  options_.device, stride_, fourcc_name(fourcc_), width_, height_,
                                  min_stride(format_, width_)));
  }
  if (const auto problem = dimension_problem(format_, width_, height_)) {
    throw DeviceError(fmt::format("v4l2 {}: the driver set {} {}x{}: {}", options_.device, fourcc_name(fourcc_), width_,
                                  height_, *problem));
  }
  settings_.pixel_format = format_;
  settings_.device_format = fourcc_name(fourcc_);
  settings_.width = width_;
  settings_.height = height_;
  settings_.stride = stride_;
  settings_.bit_depth = bit_depth_;
}

void V4l2Camera::map_buffers() {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(options_.buffers);
  req.type = shared_->type;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(shared_->fd, VIDIOC_REQBUFS, &req) < 0) {
    fail("VIDIOC_REQBUFS");
  }
  if (req.count < 2) {
    throw DeviceError(
        fmt::format("v4l2 {}: the driver granted {} buffer(s), streaming needs 2", options_.device, req.count));
  }
  std::lock_guard lock(shared_->mutex);
  shared_->buffers.assign(req.count, Buffer{});
  for (std::uint32_t i = 0; i < req.count; ++i) {
    std::array<v4l2_plane, VIDEO_MAX_PLANES> planes{};
    v4l2_buffer buf{};
    buf.type = shared_->type;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (multiplanar_) {
      buf.m.planes = planes.data();
      buf.length = VIDEO_MAX_PLANES;
    }
    if (xioctl(shared_->fd, VIDIOC_QUERYBUF, &buf) < 0) {
      fail("VIDIOC_QUERYBUF");
    }
    const std::uint32_t n = multiplanar_ ? buf.length : 1;
    for (std::uint32_t p = 0; p < n; ++p) {
      const std::size_t length = multiplanar_ ? planes[p].length : buf.length;
      const auto offset = static_cast<off_t>(multiplanar_ ? planes[p].m.mem_offset : buf.m.offset);
      void* start = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, shared_->fd, offset);
      if (start == MAP_FAILED) {
        fail("mmap");
      }
      shared_->buffers[i].planes.push_back({start, length});
    }
  }
}

void V4l2Camera::unmap_buffers() {
  std::lock_guard lock(shared_->mutex);
  if (shared_->buffers.empty()) {
    return;
  }
  for (const auto& b : shared_->buffers) {
    if (b.held) {
      throw DeviceError(
          fmt::format("v4l2 {}: frames still hold the device's buffers: release them before changing "
                      "the format or region",
                      options_.device));
    }
  }
  for (const auto& b : shared_->buffers) {
    for (const auto& p : b.planes) {
      munmap(p.start, p.length);
    }
  }
  shared_->buffers.clear();
  v4l2_requestbuffers req{};
  req.count = 0;
  req.type = shared_->type;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(shared_->fd, VIDIOC_REQBUFS, &req) < 0) {
    fail("VIDIOC_REQBUFS (free)");
  }
}

void V4l2Camera::start() {
  if (shared_->streaming) {
    return;
  }
  if (shared_->buffers.empty()) {
    map_buffers();
  }
  {
    // STREAMOFF handed every buffer back; queue all that no frame still holds.
    std::lock_guard lock(shared_->mutex);
    for (std::uint32_t i = 0; i < shared_->buffers.size(); ++i) {
      if (!shared_->buffers[i].held && !shared_->buffers[i].queued && !shared_->queue(i)) {
        fail("VIDIOC_QBUF");
      }
    }
  }
  int type = static_cast<int>(shared_->type);
  if (xioctl(shared_->fd, VIDIOC_STREAMON, &type) < 0) {
    fail("VIDIOC_STREAMON");
  }
  std::lock_guard lock(shared_->mutex);
  shared_->streaming = true;
  // Drivers number a new stream from 0 again; frame ids go on from the last one.
  sequence_ = FrameIdUnwrapper{0, 0xFFFFFFFFULL};
  drops_.restart();
}

void V4l2Camera::stop() {
  if (!shared_->streaming) {
    return;
  }
  std::lock_guard lock(shared_->mutex);
  shared_->streaming = false;
  int type = static_cast<int>(shared_->type);
  if (xioctl(shared_->fd, VIDIOC_STREAMOFF, &type) < 0) {
    fail("VIDIOC_STREAMOFF");
  }
  for (auto& b : shared_->buffers) {
    b.queued = false;
  }
  id_base_ = next_id_;
}

void V4l2Camera::pump(Duration max_wait) {
  if (!shared_->streaming) {
    return;
  }
  pollfd pfd{shared_->fd, POLLIN, 0};
  const int timeout_ms = static_cast<int>(std::max<std::int64_t>(0, max_wait.count() / 1000000));
  const int ready = poll(&pfd, 1, timeout_ms);
  if (ready < 0 && errno != EINTR) {
    fail("poll");
  }
  if ((pfd.revents & POLLERR) != 0) {
    throw DeviceError(fmt::format("v4l2 {}: device error while streaming", options_.device), true);
  }
  for (;;) {
    std::array<v4l2_plane, VIDEO_MAX_PLANES> planes{};
    v4l2_buffer buf{};
    buf.type = shared_->type;
    buf.memory = V4L2_MEMORY_MMAP;
    if (multiplanar_) {
      buf.m.planes = planes.data();
      buf.length = VIDEO_MAX_PLANES;
    }
    if (xioctl(shared_->fd, VIDIOC_DQBUF, &buf) < 0) {
      if (errno == EAGAIN) {
        return;
      }
      fail("VIDIOC_DQBUF");
    }
    const std::uint32_t index = buf.index;
    std::size_t offset = 0;
    std::size_t used = buf.bytesused;
    if (multiplanar_) {
      offset = std::min(planes[0].data_offset, planes[0].bytesused);
      used = planes[0].bytesused - offset;
    }
    Frame frame;
    frame.arrival = clock_.now();
    {
      std::lock_guard lock(shared_->mutex);
      auto& b = shared_->buffers.at(index);
      b.queued = false;
      b.held = true;
      frame.data = static_cast<const std::uint8_t*>(b.planes.at(0).start) + offset;
      used = std::min(used, b.planes[0].length - offset);
    }
    frame.raw_id = buf.sequence;
    frame.id = id_base_ + sequence_.extend(buf.sequence);
    next_id_ = std::max(next_id_, frame.id + 1);
    frame.width = width_;
    frame.height = height_;
    frame.stride = stride_;
    frame.format = format_;
    frame.bit_depth = bit_depth_;
    frame.size = used;
    frame.incomplete = (buf.flags & V4L2_BUF_FLAG_ERROR) != 0;
    if (const auto stamp = v4l2_host_stamp(buf.flags, buf.timestamp)) {
      frame.driver_stamp = stamp;
      frame.stamp_meaning = v4l2_stamp_meaning(buf.flags);
    } else {
      frame.driver_stamp = frame.arrival;
      frame.stamp_meaning = StampMeaning::buffer_dequeued;
    }
    auto shared = shared_;
    frame.owner = std::shared_ptr<const void>(frame.data, [shared, index](const void*) {
      std::lock_guard lock(shared->mutex);
      shared->buffers.at(index).held = false;
      if (shared->streaming) {
        shared->queue(index);  // stopped: the next start() queues it
      }
    });
    ++counters_.delivered;
    counters_.incomplete += frame.incomplete ? 1 : 0;
    counters_.dropped += drops_.add(frame.id);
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
    fail(what);
  }
}

void V4l2Camera::set_exposure(Duration exposure) {
  if (sensor_) {
    sensor_->set(exposure);
  } else {
    set_control(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "V4L2_CID_EXPOSURE_AUTO (manual)");
    // V4L2_CID_EXPOSURE_ABSOLUTE counts 100 us units.
    set_control(V4L2_CID_EXPOSURE_ABSOLUTE,
                static_cast<std::int32_t>(std::max<long long>(1, std::llround(to_microseconds(exposure) / 100.0))),
                "V4L2_CID_EXPOSURE_ABSOLUTE");
  }
  settings_.exposure = this->exposure();
}

void V4l2Camera::set_gain(double gain) {
  set_control(V4L2_CID_GAIN, static_cast<std::int32_t>(std::llround(gain)), "V4L2_CID_GAIN");
}

void V4l2Camera::set_frame_rate(double fps) {
  v4l2_streamparm parm{};
  parm.type = shared_->type;
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::llround(fps * 1000.0));
  if (xioctl(shared_->fd, VIDIOC_S_PARM, &parm) < 0) {
    fail("VIDIOC_S_PARM");
  }
  settings_.fps = frame_rate();
}

void V4l2Camera::set_trigger_mode(TriggerMode mode) {
  if (mode != TriggerMode::free_run) {
    throw DeviceError(fmt::format("v4l2 {}: V4L2 has no standard trigger control; only free run", options_.device));
  }
}

void V4l2Camera::software_trigger() {
  throw DeviceError(fmt::format("v4l2 {}: no software trigger in V4L2", options_.device));
}

void V4l2Camera::set_roi(const Roi& roi) {
  if (shared_->streaming) {
    throw DeviceError(fmt::format("v4l2 {}: the region can only change while stopped", options_.device));
  }
  unmap_buffers();  // the buffer size follows the region
  v4l2_selection sel{};
  sel.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;  // the selection API names capture crops without _MPLANE
  sel.target = V4L2_SEL_TGT_CROP;
  sel.r = {roi.x, roi.y, static_cast<std::uint32_t>(roi.width), static_cast<std::uint32_t>(roi.height)};
  if (xioctl(shared_->fd, VIDIOC_S_SELECTION, &sel) < 0) {
    fail("VIDIOC_S_SELECTION");
  }
  // The crop the driver chose (sel.r) sets the frame size: S_FMT again so width, height and
  // stride follow it instead of describing the uncropped sensor.
  set_format(fourcc_, sel.r.width, sel.r.height);
}

std::optional<Duration> V4l2Camera::exposure() const {
  if (sensor_) {
    return sensor_->get();
  }
  v4l2_control ctrl{V4L2_CID_EXPOSURE_ABSOLUTE, 0};
  if (xioctl(shared_->fd, VIDIOC_G_CTRL, &ctrl) < 0) {
    return std::nullopt;
  }
  return microseconds(static_cast<std::int64_t>(ctrl.value) * 100);
}

std::optional<double> V4l2Camera::frame_rate() const {
  v4l2_streamparm parm{};
  parm.type = shared_->type;
  if (xioctl(shared_->fd, VIDIOC_G_PARM, &parm) < 0 || parm.parm.capture.timeperframe.numerator == 0) {
    return std::nullopt;
  }
  return static_cast<double>(parm.parm.capture.timeperframe.denominator) / parm.parm.capture.timeperframe.numerator;
}

std::unique_ptr<FrameSource> make_v4l2_camera(const V4l2Options& options, const HostClock& clock) {
  return std::make_unique<V4l2Camera>(options, clock);
}

}  // namespace timerig::drivers::camera
