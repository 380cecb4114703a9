#pragma once
// An emulated V4L2 capture node (single- or multi-planar, MMAP streaming) that renders the mock
// camera's sensor model on the host clock, and its sensor subdevice.
//
// Time: the emulation lives on CLOCK_MONOTONIC, the host's canonical clock, like a real camera. At
// STREAMON the frame clock starts at a random phase; frame k starts exposing at t0 + k * period
// (its row r at + r * line_time), its readout ends at E_k = start + (rows - 1) * line_time +
// exposure, and it is rendered then, from the LED timeline the emulated rig fills as its firmware
// arms pulses (a pulse is registered no earlier than it is armed, so no frame rendered before can
// have missed it). The filled buffer becomes dequeueable at E_k plus the sensor's pipeline stages
// (in order), and carries the model's driver stamp with V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC and the
// TSTAMP_SRC flag of its meaning. A frame finding no queued buffer, or listed in
// `drop_sequences`, is counted (sequence number used) but never delivered, as drivers do. The
// instant the application dequeues each buffer is recorded: with the model's exposure timing it is
// the ground truth a camera-latency run is checked against (written as JSON when the node closes).
//
// Buffers are one memfd the application maps with mmap() on the node's fd (the shim forwards it);
// the node's fd itself is an eventfd that is readable while a buffer is done, so poll() works.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <linux/videodev2.h>

#include "drivers/camera/frame_encoder.hpp"
#include "drivers/camera/mock/mock_camera_params.hpp"
#include "tests/v4l2_emulation/emulation_config.hpp"
#include "tests/v4l2_emulation/led_timeline.hpp"

namespace timerig::test::v4l2_emulation {

/// The sensor both nodes control: its truth model, and the exposure the controls set.
struct SensorState {
  std::mutex mutex;
  drivers::camera::MockCameraParams params;
  bool auto_exposure = true;  ///< V4L2_EXPOSURE_APERTURE_PRIORITY until the application says manual
  std::int32_t gain = 1;
  /// The subdevice's line time (rolling shutters: the model's; otherwise a nominal 20 us).
  [[nodiscard]] Duration subdevice_line_time() const {
    return params.line_time > Duration{0} ? params.line_time : microseconds(20);
  }
};

class EmulatedVideoDevice {
 public:
  EmulatedVideoDevice(const EmulationConfig& config, std::shared_ptr<SensorState> sensor, const LedTimeline* led,
                      int fd);
  ~EmulatedVideoDevice();
  EmulatedVideoDevice(const EmulatedVideoDevice&) = delete;
  EmulatedVideoDevice& operator=(const EmulatedVideoDevice&) = delete;

  /// Handles one ioctl: 0, or -1 with errno set, as the kernel would answer.
  int ioctl(unsigned long request, void* arg);
  /// mmap() of the node at `offset` (a buffer plane's mem_offset).
  void* mmap(void* addr, std::size_t length, int prot, int flags, long offset);

 private:
  enum class State { dequeued, queued, filling, filled, done };
  struct Plane {
    std::size_t offset = 0;
    std::size_t length = 0;
    std::size_t used = 0;
  };
  struct Buffer {
    std::vector<Plane> planes;
    State state = State::dequeued;
    std::uint32_t sequence = 0;
    std::int64_t stamp_ns = 0;
    std::size_t truth = 0;  ///< index of its frame in truth_
  };
  struct FrameTruth {
    std::uint64_t stream = 0;
    std::uint32_t sequence = 0;
    std::int64_t start_ns = 0;
    std::int64_t end_ns = 0;
    std::int64_t measure_ns = 0;
    std::int64_t stamp_ns = 0;
    std::int64_t exposure_ns = 0;
    std::int64_t published_ns = 0;
    std::int64_t dequeued_ns = 0;
    std::string fate = "delivered";  ///< delivered | no_buffer | dropped_by_design | streamoff
  };
  struct Pending {
    std::uint32_t index;
    std::int64_t publish_ns;
  };

  int query_cap(v4l2_capability& cap) const;
  int enum_fmt(v4l2_fmtdesc& desc) const;
  void fill_format(v4l2_format& f) const;
  int set_format(v4l2_format& f, bool apply);
  int request_buffers(v4l2_requestbuffers& req);
  int query_buffer(v4l2_buffer& buf);
  int queue_buffer(v4l2_buffer& buf);
  int dequeue_buffer(v4l2_buffer& buf);
  int stream_on();
  int stream_off();
  int control(v4l2_control& c, bool set);
  int selection(v4l2_selection& s, bool set);
  int parm(v4l2_streamparm& p, bool set);
  void describe_buffer(std::uint32_t index, v4l2_buffer& buf) const;
  void stream_loop(std::uint64_t stream);
  void render_into(std::uint32_t index, std::int64_t start_ns, std::int64_t exposure_ns);
  void free_buffers();
  void write_truth() const;
  [[nodiscard]] std::uint32_t buffer_type() const;
  [[nodiscard]] int plane_count() const;
  [[nodiscard]] std::size_t plane_bytes(int plane) const;

  EmulationConfig config_;
  std::shared_ptr<SensorState> sensor_;
  const LedTimeline* led_;
  int fd_;
  std::set<std::uint64_t> drops_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::uint32_t fourcc_;
  int width_;
  int height_;
  double fps_;
  v4l2_rect crop_{};
  int memfd_ = -1;
  std::uint8_t* memory_ = nullptr;
  std::size_t memory_size_ = 0;
  std::vector<Buffer> buffers_;
  std::deque<std::uint32_t> queued_;
  std::deque<std::uint32_t> done_;
  bool streaming_ = false;
  bool stop_ = false;
  std::uint64_t streams_ = 0;
  std::thread thread_;
  std::unique_ptr<drivers::camera::FrameEncoder> encoder_;
  std::mt19937_64 rng_;
  std::vector<FrameTruth> truth_;
};

/// The sensor's subdevice: V4L2_CID_EXPOSURE in lines, V4L2_CID_PIXEL_RATE, V4L2_CID_HBLANK and
/// the active format, consistent with the sensor's line time.
class EmulatedSubdevice {
 public:
  static constexpr std::int32_t kHblank = 160;
  explicit EmulatedSubdevice(std::shared_ptr<SensorState> sensor) : sensor_(std::move(sensor)) {}
  int ioctl(unsigned long request, void* arg);

 private:
  [[nodiscard]] std::int64_t pixel_rate() const;
  std::shared_ptr<SensorState> sensor_;
};

}  // namespace timerig::test::v4l2_emulation
