#pragma once
// V4L2 capture with mmap streaming, single- or multi-planar (whichever the device offers; a
// device with both is driven single-planar).
//
// Configuration (bench keys in v4l2_options.hpp): the pixel format is one of the fourccs of the
// bench's `pixel_format` that the device lists (VIDIOC_ENUM_FMT), set with the bench's width and
// height by VIDIOC_S_FMT; the frame rate by VIDIOC_S_PARM; what the driver chose is read back
// (VIDIOC_G_FMT / G_PARM) into settings(). A device whose format timerig cannot read, or that
// lacks the requested one, is refused naming what it offers. A crop (set_roi) is
// VIDIOC_S_SELECTION followed by S_FMT at the cropped size, so width, height and stride follow it.
//
// Frames are the kernel's buffers, mapped once and handed out zero-copy; a buffer is queued back
// when the last copy of its Frame goes, or at the next start() if it went while stopped. The
// mappings belong to a block shared with the frames, so a frame may outlive stop() and the camera.
// Every start() queues every buffer no frame holds (STREAMOFF took them all back). Sequence gaps
// count as dropped frames.
//
// The driver stamp is the buffer's kernel timestamp when it is on CLOCK_MONOTONIC, labelled from
// V4L2_BUF_FLAG_TSTAMP_SRC_* (start of exposure or end of frame); otherwise the dequeue time.
// Exposure: with `subdevice`, V4L2_CID_EXPOSURE there (lines, v4l2_sensor_exposure.hpp); else
// V4L2_CID_EXPOSURE_AUTO manual + V4L2_CID_EXPOSURE_ABSOLUTE (100 us units). Gain: V4L2_CID_GAIN.
// V4L2 has no standard trigger control: only free run is accepted.

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/time/clock.hpp"
#include "drivers/camera/frame_id_unwrapper.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/v4l2/v4l2_options.hpp"
#include "drivers/camera/v4l2/v4l2_sensor_exposure.hpp"

namespace timerig::drivers::camera {

class V4l2Camera final : public FrameSource {
 public:
  V4l2Camera(V4l2Options options, const HostClock& clock);
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  [[nodiscard]] std::string name() const override { return "v4l2:" + options_.device; }
  [[nodiscard]] std::string model() const override { return model_; }
  void start() override;
  void stop() override;
  void pump(Duration max_wait) override;
  std::vector<Frame> take_frames() override;
  [[nodiscard]] FrameCounters counters() const override { return counters_; }
  [[nodiscard]] std::optional<StreamSettings> settings() const override { return settings_; }

  void set_exposure(Duration exposure) override;
  void set_gain(double gain) override;
  void set_frame_rate(double fps) override;
  void set_trigger_mode(TriggerMode mode) override;
  void software_trigger() override;
  void set_roi(const Roi& roi) override;
  [[nodiscard]] std::optional<Duration> exposure() const override;
  [[nodiscard]] std::optional<double> frame_rate() const override;

 private:
  struct Plane {
    void* start = nullptr;
    std::size_t length = 0;
  };
  struct Buffer {
    std::vector<Plane> planes;
    bool queued = false;  ///< owned by the driver
    bool held = false;    ///< a Frame refers to it
  };
  /// Shared with the frames' owners, so a frame released after stop() or destruction is safe.
  struct Shared {
    int fd = -1;
    std::uint32_t type = 0;
    bool streaming = false;
    std::vector<Buffer> buffers;
    std::mutex mutex;
    ~Shared();
    /// VIDIOC_QBUF of buffer `index` (under `mutex`); false when the driver refused it.
    bool queue(std::uint32_t index);
  };

  void choose_format(const StreamRequest& request);
  void set_format(std::uint32_t fourcc, std::uint32_t width, std::uint32_t height);
  void read_format();
  void map_buffers();
  void unmap_buffers();
  void set_control(std::uint32_t id, std::int32_t value, const char* what);
  [[noreturn]] void fail(const char* what) const;

  V4l2Options options_;
  std::string model_;
  const HostClock& clock_;
  std::shared_ptr<Shared> shared_;
  bool multiplanar_ = false;
  std::uint32_t fourcc_ = 0;
  int planes_ = 1;
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
  int bit_depth_ = 8;
  PixelFormat format_ = PixelFormat::mono8;
  StreamSettings settings_;
  std::unique_ptr<V4l2SensorExposure> sensor_;
  FrameIdUnwrapper sequence_{0, 0xFFFFFFFFULL};
  std::uint64_t id_base_ = 0;  ///< the first id of the current stream (ids go on across restarts)
  std::uint64_t next_id_ = 0;
  DropCounter drops_;
  std::deque<Frame> queue_;
  FrameCounters counters_;
};

}  // namespace timerig::drivers::camera
