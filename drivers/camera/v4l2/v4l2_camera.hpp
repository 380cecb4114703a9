#pragma once
// V4L2 capture with mmap streaming. Frames are the kernel's buffers, mapped once and handed out
// zero-copy; a buffer is queued back to the driver when the last copy of its Frame is released.
// The driver stamp is the buffer's kernel timestamp when it is on CLOCK_MONOTONIC, labelled from
// V4L2_BUF_FLAG_TSTAMP_SRC_* (start of exposure or end of frame); otherwise the dequeue time.
// Controls: exposure (V4L2_CID_EXPOSURE_ABSOLUTE, 100 us units, auto exposure off), gain
// (V4L2_CID_GAIN), frame rate (VIDIOC_S_PARM), ROI (VIDIOC_S_SELECTION crop). V4L2 has no standard
// trigger control: only free run is accepted.

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "core/time/clock.hpp"
#include "drivers/camera/frame_id_unwrapper.hpp"
#include "drivers/camera/frame_source.hpp"

namespace timerig::drivers::camera {

class V4l2Camera final : public FrameSource {
 public:
  V4l2Camera(std::string device, std::string model, int buffers, const HostClock& clock);
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  [[nodiscard]] std::string name() const override { return "v4l2:" + device_; }
  [[nodiscard]] std::string model() const override { return model_; }
  void start() override;
  void stop() override;
  void pump(Duration max_wait) override;
  std::vector<Frame> take_frames() override;
  [[nodiscard]] FrameCounters counters() const override { return counters_; }

  void set_exposure(Duration exposure) override;
  void set_gain(double gain) override;
  void set_frame_rate(double fps) override;
  void set_trigger_mode(TriggerMode mode) override;
  void software_trigger() override;
  void set_roi(const Roi& roi) override;
  [[nodiscard]] std::optional<Duration> exposure() const override;
  [[nodiscard]] std::optional<double> frame_rate() const override;

 private:
  struct Mapping {
    void* start = nullptr;
    std::size_t length = 0;
  };
  /// Shared with the frames' owners, so a frame released after stop() or destruction is safe.
  struct Shared {
    int fd = -1;
    bool streaming = false;
    std::vector<Mapping> maps;
    ~Shared();
  };
  void set_control(std::uint32_t id, std::int32_t value, const char* what);
  void map_buffers();

  std::string device_;
  std::string model_;
  int buffers_;
  const HostClock& clock_;
  std::shared_ptr<Shared> shared_;
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
  PixelFormat format_ = PixelFormat::other;
  FrameIdUnwrapper sequence_{0, 0xFFFFFFFFULL};
  std::deque<Frame> queue_;
  FrameCounters counters_;
};

}  // namespace timerig::drivers::camera
