#include "tests/v4l2_emulation/emulated_video_device.hpp"

#include <linux/v4l2-subdev.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/sim/rng.hpp"
#include "drivers/camera/mock/mock_sensor.hpp"
#include "drivers/camera/v4l2/v4l2_formats.hpp"

namespace timerig::test::v4l2_emulation {

namespace cam = drivers::camera;

namespace {
std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

/// steady_clock is CLOCK_MONOTONIC on Linux: a wake-up time for condition variables.
std::chrono::steady_clock::time_point steady_at(std::int64_t ns) {
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns));
}

int fail(int error) {
  errno = error;
  return -1;
}

void drain(int fd) {
  std::uint64_t value = 0;
  (void)!read(fd, &value, sizeof value);
}

std::size_t page_round(std::size_t n) { return (n + 4095) / 4096 * 4096; }
}  // namespace

EmulatedVideoDevice::EmulatedVideoDevice(const EmulationConfig& config, std::shared_ptr<SensorState> sensor,
                                         const LedTimeline* led, int fd)
    : config_(config),
      sensor_(std::move(sensor)),
      led_(led),
      fd_(fd),
      drops_(config.drop_sequences.begin(), config.drop_sequences.end()),
      fourcc_(config.formats.front()),
      width_(config.sensor.width),
      height_(config.sensor.height),
      fps_(config.sensor.fps),
      rng_(sim::Rng::stream(config.seed, "emulated-v4l2").next_u64()) {
  crop_ = {0, 0, static_cast<std::uint32_t>(width_), static_cast<std::uint32_t>(height_)};
}

EmulatedVideoDevice::~EmulatedVideoDevice() {
  stream_off();
  free_buffers();
  write_truth();
}

std::uint32_t EmulatedVideoDevice::buffer_type() const {
  return config_.multiplanar ? V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE : V4L2_BUF_TYPE_VIDEO_CAPTURE;
}

int EmulatedVideoDevice::plane_count() const {
  const auto code = cam::from_v4l2_fourcc(fourcc_);
  return config_.multiplanar && code ? code->planes : 1;
}

std::size_t EmulatedVideoDevice::plane_bytes(int plane) const {
  const auto code = cam::from_v4l2_fourcc(fourcc_);
  const auto w = static_cast<std::size_t>(width_);
  const auto h = static_cast<std::size_t>(height_);
  if (!code) {
    return w * h * 3;  // a format the emulation cannot render: room for 24-bit pixels
  }
  if (code->format == cam::PixelFormat::mjpeg) {
    return w * h * 2;
  }
  const std::size_t stride = cam::min_stride(code->format, width_) + config_.stride_padding;
  if (code->planes == 1 || !config_.multiplanar) {
    return cam::frame_bytes(code->format, height_, stride);
  }
  if (plane == 0) {
    return stride * h;
  }
  return code->planes == 2 ? stride * (h / 2) : (stride / 2) * (h / 2);
}

int EmulatedVideoDevice::ioctl(unsigned long request, void* arg) {
  switch (request) {
    case VIDIOC_QUERYCAP:
      return query_cap(*static_cast<v4l2_capability*>(arg));
    case VIDIOC_ENUM_FMT:
      return enum_fmt(*static_cast<v4l2_fmtdesc*>(arg));
    case VIDIOC_G_FMT: {
      auto& f = *static_cast<v4l2_format*>(arg);
      if (f.type != buffer_type()) {
        return fail(EINVAL);
      }
      std::lock_guard lock(mutex_);
      fill_format(f);
      return 0;
    }
    case VIDIOC_S_FMT:
      return set_format(*static_cast<v4l2_format*>(arg), true);
    case VIDIOC_TRY_FMT:
      return set_format(*static_cast<v4l2_format*>(arg), false);
    case VIDIOC_REQBUFS:
      return request_buffers(*static_cast<v4l2_requestbuffers*>(arg));
    case VIDIOC_QUERYBUF:
      return query_buffer(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_QBUF:
      return queue_buffer(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_DQBUF:
      return dequeue_buffer(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_STREAMON:
      return *static_cast<int*>(arg) == static_cast<int>(buffer_type()) ? stream_on() : fail(EINVAL);
    case VIDIOC_STREAMOFF:
      return *static_cast<int*>(arg) == static_cast<int>(buffer_type()) ? stream_off() : fail(EINVAL);
    case VIDIOC_G_CTRL:
      return control(*static_cast<v4l2_control*>(arg), false);
    case VIDIOC_S_CTRL:
      return control(*static_cast<v4l2_control*>(arg), true);
    case VIDIOC_G_SELECTION:
      return selection(*static_cast<v4l2_selection*>(arg), false);
    case VIDIOC_S_SELECTION:
      return selection(*static_cast<v4l2_selection*>(arg), true);
    case VIDIOC_G_PARM:
      return parm(*static_cast<v4l2_streamparm*>(arg), false);
    case VIDIOC_S_PARM:
      return parm(*static_cast<v4l2_streamparm*>(arg), true);
    default:
      return fail(ENOTTY);
  }
}

int EmulatedVideoDevice::query_cap(v4l2_capability& cap) const {
  cap = {};
  std::strncpy(reinterpret_cast<char*>(cap.driver), "timerig-emu", sizeof cap.driver - 1);
  std::strncpy(reinterpret_cast<char*>(cap.card), "timerig emulated camera", sizeof cap.card - 1);
  std::strncpy(reinterpret_cast<char*>(cap.bus_info), "platform:timerig-emu", sizeof cap.bus_info - 1);
  cap.version = 0x060100;
  cap.device_caps = (config_.multiplanar ? V4L2_CAP_VIDEO_CAPTURE_MPLANE : V4L2_CAP_VIDEO_CAPTURE) | V4L2_CAP_STREAMING;
  cap.capabilities = cap.device_caps | V4L2_CAP_DEVICE_CAPS;
  return 0;
}

int EmulatedVideoDevice::enum_fmt(v4l2_fmtdesc& desc) const {
  if (desc.type != buffer_type() || desc.index >= config_.formats.size()) {
    return fail(EINVAL);
  }
  const std::uint32_t fourcc = config_.formats[desc.index];
  desc.pixelformat = fourcc;
  desc.flags = cam::from_v4l2_fourcc(fourcc) && cam::from_v4l2_fourcc(fourcc)->format == cam::PixelFormat::mjpeg
                   ? V4L2_FMT_FLAG_COMPRESSED
                   : 0;
  std::strncpy(reinterpret_cast<char*>(desc.description), cam::fourcc_name(fourcc).c_str(),
               sizeof desc.description - 1);
  return 0;
}

void EmulatedVideoDevice::fill_format(v4l2_format& f) const {
  const auto code = cam::from_v4l2_fourcc(fourcc_);
  const bool jpeg = code && code->format == cam::PixelFormat::mjpeg;
  const std::size_t stride =
      jpeg ? 0
           : (code ? cam::min_stride(code->format, width_) : static_cast<std::size_t>(width_) * 3) +
                 config_.stride_padding;
  if (config_.multiplanar) {
    auto& mp = f.fmt.pix_mp;
    mp = {};
    mp.width = static_cast<std::uint32_t>(width_);
    mp.height = static_cast<std::uint32_t>(height_);
    mp.pixelformat = fourcc_;
    mp.field = V4L2_FIELD_NONE;
    mp.num_planes = static_cast<std::uint8_t>(plane_count());
    for (int p = 0; p < plane_count(); ++p) {
      const bool chroma_planar = code && code->planes == 3 && p > 0;
      mp.plane_fmt[p].bytesperline = static_cast<std::uint32_t>(chroma_planar ? stride / 2 : stride);
      mp.plane_fmt[p].sizeimage = static_cast<std::uint32_t>(plane_bytes(p));
    }
  } else {
    auto& pix = f.fmt.pix;
    pix = {};
    pix.width = static_cast<std::uint32_t>(width_);
    pix.height = static_cast<std::uint32_t>(height_);
    pix.pixelformat = fourcc_;
    pix.field = V4L2_FIELD_NONE;
    pix.bytesperline = static_cast<std::uint32_t>(stride);
    pix.sizeimage = static_cast<std::uint32_t>(plane_bytes(0));
    pix.colorspace = V4L2_COLORSPACE_SRGB;
  }
}

int EmulatedVideoDevice::set_format(v4l2_format& f, bool apply) {
  if (f.type != buffer_type()) {
    return fail(EINVAL);
  }
  std::lock_guard lock(mutex_);
  if (apply && !buffers_.empty()) {
    return fail(EBUSY);
  }
  const std::uint32_t asked = config_.multiplanar ? f.fmt.pix_mp.pixelformat : f.fmt.pix.pixelformat;
  const std::uint32_t w = config_.multiplanar ? f.fmt.pix_mp.width : f.fmt.pix.width;
  const std::uint32_t h = config_.multiplanar ? f.fmt.pix_mp.height : f.fmt.pix.height;
  const auto saved = std::make_tuple(fourcc_, width_, height_);
  // Like drivers: an unknown format becomes the default one; the size is fitted to the crop,
  // rounded to what every format here can hold.
  fourcc_ = std::find(config_.formats.begin(), config_.formats.end(), asked) != config_.formats.end()
                ? asked
                : config_.formats.front();
  width_ = std::clamp(static_cast<int>(w), 16, static_cast<int>(crop_.width)) / 4 * 4;
  height_ = std::clamp(static_cast<int>(h), 16, static_cast<int>(crop_.height)) / 2 * 2;
  fill_format(f);
  if (!apply) {
    std::tie(fourcc_, width_, height_) = saved;
  }
  return 0;
}

int EmulatedVideoDevice::request_buffers(v4l2_requestbuffers& req) {
  if (req.type != buffer_type() || req.memory != V4L2_MEMORY_MMAP) {
    return fail(EINVAL);
  }
  std::lock_guard lock(mutex_);
  if (streaming_) {
    return fail(EBUSY);
  }
  free_buffers();
  req.capabilities = V4L2_BUF_CAP_SUPPORTS_MMAP;
  if (req.count == 0) {
    return 0;
  }
  const std::uint32_t n = std::clamp<std::uint32_t>(req.count, 2, 8);
  buffers_.assign(n, Buffer{});
  std::size_t offset = 0;
  for (auto& b : buffers_) {
    for (int p = 0; p < plane_count(); ++p) {
      b.planes.push_back({offset, plane_bytes(p), 0});
      offset += page_round(plane_bytes(p));
    }
  }
  memfd_ = memfd_create("timerig-emulated-v4l2", MFD_CLOEXEC);
  if (memfd_ < 0 || ftruncate(memfd_, static_cast<off_t>(offset)) != 0) {
    return fail(ENOMEM);
  }
  memory_size_ = offset;
  void* mem = ::mmap(nullptr, memory_size_, PROT_READ | PROT_WRITE, MAP_SHARED, memfd_, 0);
  if (mem == MAP_FAILED) {
    return fail(ENOMEM);
  }
  memory_ = static_cast<std::uint8_t*>(mem);
  req.count = n;
  return 0;
}

void EmulatedVideoDevice::free_buffers() {
  if (memory_ != nullptr) {
    munmap(memory_, memory_size_);
    memory_ = nullptr;
  }
  if (memfd_ >= 0) {
    close(memfd_);
    memfd_ = -1;
  }
  buffers_.clear();
  queued_.clear();
  done_.clear();
}

void EmulatedVideoDevice::describe_buffer(std::uint32_t index, v4l2_buffer& buf) const {
  const Buffer& b = buffers_[index];
  const std::uint32_t type = buf.type;
  v4l2_plane* planes = buf.m.planes;
  buf = {};
  buf.index = index;
  buf.type = type;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.field = V4L2_FIELD_NONE;
  buf.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_MAPPED |
              (config_.sensor.stamp == cam::StampMeaning::start_of_exposure ? V4L2_BUF_FLAG_TSTAMP_SRC_SOE
                                                                            : V4L2_BUF_FLAG_TSTAMP_SRC_EOF);
  if (b.state == State::queued || b.state == State::filling || b.state == State::filled) {
    buf.flags |= V4L2_BUF_FLAG_QUEUED;
  } else if (b.state == State::done) {
    buf.flags |= V4L2_BUF_FLAG_DONE;
  }
  buf.sequence = b.sequence;
  buf.timestamp.tv_sec = b.stamp_ns / 1'000'000'000;
  buf.timestamp.tv_usec = (b.stamp_ns % 1'000'000'000) / 1000;
  if (config_.multiplanar) {
    buf.m.planes = planes;
    buf.length = static_cast<std::uint32_t>(b.planes.size());
    for (std::size_t p = 0; p < b.planes.size(); ++p) {
      planes[p] = {};
      planes[p].bytesused = static_cast<std::uint32_t>(b.planes[p].used);
      planes[p].length = static_cast<std::uint32_t>(b.planes[p].length);
      planes[p].m.mem_offset = static_cast<std::uint32_t>(b.planes[p].offset);
    }
  } else {
    buf.bytesused = static_cast<std::uint32_t>(b.planes[0].used);
    buf.length = static_cast<std::uint32_t>(b.planes[0].length);
    buf.m.offset = static_cast<std::uint32_t>(b.planes[0].offset);
  }
}

int EmulatedVideoDevice::query_buffer(v4l2_buffer& buf) {
  std::lock_guard lock(mutex_);
  if (buf.type != buffer_type() || buf.index >= buffers_.size() ||
      (config_.multiplanar && (buf.m.planes == nullptr || buf.length < buffers_[buf.index].planes.size()))) {
    return fail(EINVAL);
  }
  describe_buffer(buf.index, buf);
  return 0;
}

int EmulatedVideoDevice::queue_buffer(v4l2_buffer& buf) {
  std::lock_guard lock(mutex_);
  if (buf.type != buffer_type() || buf.memory != V4L2_MEMORY_MMAP || buf.index >= buffers_.size() ||
      buffers_[buf.index].state != State::dequeued ||
      (config_.multiplanar && (buf.m.planes == nullptr || buf.length < buffers_[buf.index].planes.size()))) {
    return fail(EINVAL);
  }
  buffers_[buf.index].state = State::queued;
  queued_.push_back(buf.index);
  describe_buffer(buf.index, buf);
  return 0;
}

int EmulatedVideoDevice::dequeue_buffer(v4l2_buffer& buf) {
  std::unique_lock lock(mutex_);
  if (buf.type != buffer_type() || buf.memory != V4L2_MEMORY_MMAP || !streaming_ ||
      (config_.multiplanar && buf.m.planes == nullptr)) {
    return fail(EINVAL);
  }
  if (done_.empty()) {
    return fail(EAGAIN);
  }
  const std::uint32_t index = done_.front();
  done_.pop_front();
  if (done_.empty()) {
    drain(fd_);
  }
  Buffer& b = buffers_[index];
  b.state = State::dequeued;
  truth_[b.truth].dequeued_ns = monotonic_ns();
  describe_buffer(index, buf);
  return 0;
}

int EmulatedVideoDevice::stream_on() {
  std::lock_guard lock(mutex_);
  if (buffers_.empty()) {
    return fail(EINVAL);
  }
  if (streaming_) {
    return 0;
  }
  const auto code = cam::from_v4l2_fourcc(fourcc_);
  encoder_ =
      code ? std::make_unique<cam::FrameEncoder>(
                 code->format, cam::JpegOptions{sensor_->params.jpeg_quality, sensor_->params.jpeg_restart_interval},
                 code->bit_depth)
           : nullptr;
  streaming_ = true;
  stop_ = false;
  const std::uint64_t stream = ++streams_;
  thread_ = std::thread([this, stream] { stream_loop(stream); });
  return 0;
}

int EmulatedVideoDevice::stream_off() {
  {
    std::lock_guard lock(mutex_);
    if (!streaming_) {
      return 0;
    }
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
  std::lock_guard lock(mutex_);
  for (auto& b : buffers_) {
    if (b.state == State::filling || b.state == State::filled) {
      truth_[b.truth].fate = "streamoff";
    }
    b.state = State::dequeued;
  }
  queued_.clear();
  done_.clear();
  drain(fd_);
  streaming_ = false;
  return 0;
}

void EmulatedVideoDevice::stream_loop(std::uint64_t stream) {
  std::unique_lock lock(mutex_);
  sim::Rng pipeline_rng(rng_());
  const auto period = static_cast<std::int64_t>(std::llround(1e9 / fps_));
  const std::int64_t t0 = monotonic_ns() + 2'000'000 +
                          static_cast<std::int64_t>(pipeline_rng.uniform(0.0, 1.0) * static_cast<double>(period));
  std::deque<Pending> pending;
  std::uint32_t sequence = 0;  // drivers number each stream from 0
  std::int64_t last_publish = 0;
  for (std::int64_t k = 0; !stop_;) {
    std::int64_t line = 0;
    std::int64_t exposure = 0;
    cam::StampMeaning meaning{};
    std::int64_t stamp_offset = 0;
    {
      std::lock_guard sensor(sensor_->mutex);
      line = sensor_->params.line_time.count();
      exposure = sensor_->params.exposure.count();
      meaning = sensor_->params.stamp;
      stamp_offset = sensor_->params.stamp_offset.count();
    }
    const std::int64_t start = t0 + k * period;
    const std::int64_t end = start + line * (height_ - 1) + exposure;
    const std::int64_t next = pending.empty() ? end : std::min(end, pending.front().publish_ns);
    wake_.wait_until(lock, steady_at(next), [this] { return stop_; });
    if (stop_) {
      break;
    }
    const std::int64_t now = monotonic_ns();
    while (!pending.empty() && pending.front().publish_ns <= now) {
      Buffer& b = buffers_[pending.front().index];
      b.state = State::done;
      truth_[b.truth].published_ns = now;
      done_.push_back(pending.front().index);
      pending.pop_front();
      const std::uint64_t one = 1;
      (void)!write(fd_, &one, sizeof one);
    }
    if (now < end) {
      continue;
    }
    // Frame k has been read out: count it, render it into the next queued buffer.
    FrameTruth t;
    t.stream = stream;
    t.sequence = sequence++;
    t.start_ns = start;
    t.end_ns = end;
    t.exposure_ns = exposure;
    t.measure_ns = start + line * (height_ - 1) / 2 + exposure / 2;
    t.stamp_ns = (meaning == cam::StampMeaning::start_of_exposure ? start : end) + stamp_offset;
    ++k;
    if (drops_.count(t.sequence) != 0) {
      t.fate = "dropped_by_design";
      truth_.push_back(t);
      continue;
    }
    if (queued_.empty()) {
      t.fate = "no_buffer";
      truth_.push_back(t);
      continue;
    }
    const std::uint32_t index = queued_.front();
    queued_.pop_front();
    Buffer& b = buffers_[index];
    b.state = State::filling;
    b.sequence = t.sequence;
    b.stamp_ns = t.stamp_ns;
    b.truth = truth_.size();
    truth_.push_back(t);
    lock.unlock();
    render_into(index, start, exposure);
    lock.lock();
    if (stop_) {
      break;
    }
    b.state = State::filled;
    Duration latency{0};
    for (const auto& stage : sensor_->params.pipeline) {
      latency += stage.latency->sample(pipeline_rng);
    }
    const std::int64_t publish = std::max({end + latency.count(), last_publish, monotonic_ns()});
    last_publish = publish;
    pending.push_back({index, publish});
  }
}

void EmulatedVideoDevice::render_into(std::uint32_t index, std::int64_t start_ns, std::int64_t exposure_ns) {
  // Runs without mutex_: the buffer is ours (filling) until published, and the format cannot
  // change while streaming.
  Buffer& b = buffers_[index];
  if (!encoder_) {
    for (auto& p : b.planes) {
      std::memset(memory_ + p.offset, 0, p.length);
      p.used = p.length;
    }
    return;
  }
  cam::MockCameraParams params;
  double gain = 1.0;
  {
    std::lock_guard sensor(sensor_->mutex);
    params = sensor_->params;
    gain = sensor_->gain;
  }
  params.width = width_;
  params.height = height_;
  params.pixel_format = encoder_->format();
  params.led_roi.width = std::min(params.led_roi.width, width_ - std::min(params.led_roi.x, width_));
  params.led_roi.height = std::min(params.led_roi.height, height_ - std::min(params.led_roi.y, height_));
  const LedTimeline* led = led_;
  cv::RNG noise(static_cast<std::uint64_t>(start_ns) ^ config_.seed);
  const cv::Mat light = cam::render_light(
      params,
      led != nullptr ? cam::LightIntegral([led](SimTime a, SimTime c) { return led->integral(a.ns(), c.ns()); })
                     : nullptr,
      SimTime::from_ns(start_ns), Duration{exposure_ns}, gain, noise);
  std::vector<std::uint8_t> bytes;
  const std::size_t stride = encoder_->format() == cam::PixelFormat::mjpeg
                                 ? 0
                                 : cam::min_stride(encoder_->format(), width_) + config_.stride_padding;
  encoder_->encode(light, bytes, stride);
  std::size_t at = 0;
  for (std::size_t p = 0; p < b.planes.size(); ++p) {
    const std::size_t n =
        p + 1 == b.planes.size() ? bytes.size() - at : std::min(b.planes[p].length, bytes.size() - at);
    std::memcpy(memory_ + b.planes[p].offset, bytes.data() + at, std::min(n, b.planes[p].length));
    b.planes[p].used = std::min(n, b.planes[p].length);
    at += n;
  }
}

void* EmulatedVideoDevice::mmap(void* addr, std::size_t length, int prot, int flags, long offset) {
  std::lock_guard lock(mutex_);
  if (memfd_ < 0 || offset < 0 || static_cast<std::size_t>(offset) + length > memory_size_) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  return ::mmap(addr, length, prot, flags, memfd_, offset);
}

int EmulatedVideoDevice::control(v4l2_control& c, bool set) {
  std::lock_guard sensor(sensor_->mutex);
  const auto period = from_seconds(1.0 / fps_);
  switch (c.id) {
    case V4L2_CID_EXPOSURE_AUTO:
      if (!set) {
        c.value = sensor_->auto_exposure ? V4L2_EXPOSURE_APERTURE_PRIORITY : V4L2_EXPOSURE_MANUAL;
        return 0;
      }
      if (c.value != V4L2_EXPOSURE_MANUAL && c.value != V4L2_EXPOSURE_APERTURE_PRIORITY) {
        return fail(ERANGE);
      }
      sensor_->auto_exposure = c.value == V4L2_EXPOSURE_APERTURE_PRIORITY;
      return 0;
    case V4L2_CID_EXPOSURE_ABSOLUTE:
      if (!set) {
        c.value = static_cast<std::int32_t>(sensor_->params.exposure.count() / 100'000);
        return 0;
      }
      if (c.value < 1) {
        return fail(ERANGE);
      }
      // Inactive while auto exposure runs: accepted, without effect (V4L2_CTRL_FLAG_INACTIVE).
      if (!sensor_->auto_exposure) {
        sensor_->params.exposure = std::min(microseconds(100LL * c.value), period - microseconds(100));
      }
      return 0;
    case V4L2_CID_GAIN:
      if (set) {
        sensor_->gain = c.value;
      } else {
        c.value = sensor_->gain;
      }
      return 0;
    default:
      return fail(EINVAL);
  }
}

int EmulatedVideoDevice::selection(v4l2_selection& s, bool set) {
  if (s.type != V4L2_BUF_TYPE_VIDEO_CAPTURE && s.type != buffer_type()) {
    return fail(EINVAL);
  }
  std::lock_guard lock(mutex_);
  const v4l2_rect bounds{0, 0, static_cast<std::uint32_t>(config_.sensor.width),
                         static_cast<std::uint32_t>(config_.sensor.height)};
  if (!set) {
    s.r = s.target == V4L2_SEL_TGT_CROP ? crop_ : bounds;
    return 0;
  }
  if (s.target != V4L2_SEL_TGT_CROP) {
    return fail(EINVAL);
  }
  if (!buffers_.empty()) {
    return fail(EBUSY);
  }
  v4l2_rect r = s.r;
  r.left = std::clamp(r.left, 0, static_cast<std::int32_t>(bounds.width) - 16) / 2 * 2;
  r.top = std::clamp(r.top, 0, static_cast<std::int32_t>(bounds.height) - 16) / 2 * 2;
  r.width = std::clamp<std::uint32_t>(r.width, 16, bounds.width - static_cast<std::uint32_t>(r.left)) / 4 * 4;
  r.height = std::clamp<std::uint32_t>(r.height, 16, bounds.height - static_cast<std::uint32_t>(r.top)) / 2 * 2;
  crop_ = r;
  s.r = r;
  // The frame no longer fits a crop smaller than it; S_FMT brings it back in line.
  width_ = std::min(width_, static_cast<int>(r.width));
  height_ = std::min(height_, static_cast<int>(r.height));
  return 0;
}

int EmulatedVideoDevice::parm(v4l2_streamparm& p, bool set) {
  if (p.type != buffer_type()) {
    return fail(EINVAL);
  }
  std::lock_guard lock(mutex_);
  if (set) {
    if (streaming_) {
      return fail(EBUSY);
    }
    const auto& t = p.parm.capture.timeperframe;
    if (t.numerator != 0 && t.denominator != 0) {
      fps_ = std::clamp(static_cast<double>(t.denominator) / t.numerator, 1.0, 240.0);
    }
  }
  p.parm.capture = {};
  p.parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
  p.parm.capture.timeperframe.numerator = 1000;
  p.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::llround(fps_ * 1000));
  return 0;
}

void EmulatedVideoDevice::write_truth() const {
  if (config_.truth.empty()) {
    return;
  }
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& t : truth_) {
    frames.push_back({{"stream", t.stream},
                      {"sequence", t.sequence},
                      {"start_ns", t.start_ns},
                      {"end_ns", t.end_ns},
                      {"measure_ns", t.measure_ns},
                      {"stamp_ns", t.stamp_ns},
                      {"exposure_ns", t.exposure_ns},
                      {"published_ns", t.published_ns},
                      {"dequeued_ns", t.dequeued_ns},
                      {"fate", t.fate}});
  }
  nlohmann::json pulses = nlohmann::json::array();
  if (led_ != nullptr) {
    for (const auto& p : led_->pulses()) {
      pulses.push_back({{"on_ns", p.on_ns}, {"off_ns", p.off_ns}});
    }
  }
  const auto& s = sensor_->params;
  const nlohmann::json truth = {
      {"format", cam::fourcc_name(fourcc_)},
      {"width", width_},
      {"height", height_},
      {"fps", fps_},
      {"line_time_us", to_microseconds(s.line_time)},
      {"stamp", s.stamp == cam::StampMeaning::start_of_exposure ? "start_of_exposure" : "end_of_readout"},
      {"streams", streams_},
      {"frames", frames},
      {"pulses", pulses}};
  std::ofstream(config_.truth) << truth.dump(1) << "\n";
}

std::int64_t EmulatedSubdevice::pixel_rate() const {
  return std::llround((sensor_->params.width + kHblank) / to_seconds(sensor_->subdevice_line_time()));
}

int EmulatedSubdevice::ioctl(unsigned long request, void* arg) {
  std::lock_guard lock(sensor_->mutex);
  // The exposure the subdevice holds is whole lines of its line time, as the backend computes it.
  const double line_s = static_cast<double>(sensor_->params.width + kHblank) / static_cast<double>(pixel_rate());
  switch (request) {
    case VIDIOC_G_EXT_CTRLS: {
      auto& controls = *static_cast<v4l2_ext_controls*>(arg);
      for (std::uint32_t i = 0; i < controls.count; ++i) {
        if (controls.controls[i].id != V4L2_CID_PIXEL_RATE) {
          controls.error_idx = i;
          return fail(EINVAL);
        }
        controls.controls[i].value64 = pixel_rate();
      }
      return 0;
    }
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL: {
      auto& c = *static_cast<v4l2_control*>(arg);
      if (c.id == V4L2_CID_HBLANK && request == VIDIOC_G_CTRL) {
        c.value = kHblank;
        return 0;
      }
      if (c.id != V4L2_CID_EXPOSURE) {
        return fail(EINVAL);
      }
      if (request == VIDIOC_G_CTRL) {
        c.value = static_cast<std::int32_t>(std::llround(to_seconds(sensor_->params.exposure) / line_s));
        return 0;
      }
      if (c.value < 1) {
        return fail(ERANGE);
      }
      sensor_->params.exposure = from_seconds(c.value * line_s);
      return 0;
    }
    case VIDIOC_SUBDEV_G_FMT: {
      auto& f = *static_cast<v4l2_subdev_format*>(arg);
      f.format = {};
      f.format.width = static_cast<std::uint32_t>(sensor_->params.width);
      f.format.height = static_cast<std::uint32_t>(sensor_->params.height);
      f.format.code = 0x3001;  // MEDIA_BUS_FMT_SBGGR8_1X8, as a raw sensor's
      f.format.field = V4L2_FIELD_NONE;
      return 0;
    }
    default:
      return fail(ENOTTY);
  }
}

}  // namespace timerig::test::v4l2_emulation
