#pragma once
// Aravis 0.8: GigE Vision and USB3 Vision cameras (and Aravis's own fake ones) behind FrameSource.
//
// Stamps: `camera_stamp` is the buffer's device timestamp (the camera's clock, ns);
// `driver_stamp` is Aravis's system timestamp, taken when the host received the frame's first data
// (GigE leader packet), moved from CLOCK_REALTIME onto the canonical monotonic clock by the
// realtime-minus-monotonic offset read beside it; `arrival` is when the buffer was popped.
// Buffers are handed out zero-copy and pushed back to the stream when the last Frame copy goes.
// A GigE device whose timestamp tick frequency is 0 has no clock Aravis can read: Aravis then
// stamps its buffers with the host's receipt (CLOCK_REALTIME), which is host time, so such frames
// carry no `camera_stamp`.
// Buffers whose status is MISSING_PACKETS are delivered flagged `incomplete`; other failures count
// in `failed`. GigE Vision 1.x block ids are 16 bits (65535 -> 1) and are unwrapped; their gaps
// count as dropped frames.
//
// Configuration (aravis_options.hpp): PixelFormat from the bench's `pixel_format` (the GenICam
// names behind it that the camera lists), Width/Height, ExposureAuto off before ExposureTime, the
// frame rate and the trigger; what the camera then holds is read back into settings(). Rows are
// the image's width plus the padding the leader announces (GigE Vision x_padding).

#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "core/time/clock.hpp"
#include "drivers/camera/aravis/aravis_control_lost.hpp"
#include "drivers/camera/aravis/aravis_options.hpp"
#include "drivers/camera/frame_id_unwrapper.hpp"
#include "drivers/camera/frame_source.hpp"

typedef struct _ArvCamera ArvCamera;
typedef struct _ArvStream ArvStream;

namespace timerig::drivers::camera {

class AravisCamera final : public FrameSource {
 public:
  AravisCamera(const std::string& device_id, std::string model, int buffers, const HostClock& clock);
  /// Opens the camera and configures it as the bench asks.
  AravisCamera(const AravisOptions& options, const HostClock& clock);
  ~AravisCamera() override;
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  [[nodiscard]] std::string name() const override { return "aravis:" + device_id_; }
  [[nodiscard]] std::string model() const override { return model_; }
  void start() override;
  void stop() override;
  void pump(Duration max_wait) override;
  std::vector<Frame> take_frames() override;
  [[nodiscard]] FrameCounters counters() const override { return counters_; }
  [[nodiscard]] std::optional<StreamSettings> settings() const override;

  void set_exposure(Duration exposure) override;
  void set_gain(double gain) override;
  void set_frame_rate(double fps) override;
  void set_trigger_mode(TriggerMode mode) override;
  void software_trigger() override;
  [[nodiscard]] std::vector<TriggerSource> trigger_sources() const override;
  void set_trigger_input(const TriggerInput& input) override;
  void set_roi(const Roi& roi) override;
  [[nodiscard]] std::optional<Duration> exposure() const override;
  [[nodiscard]] std::optional<double> frame_rate() const override;

  /// The Line input used in line-trigger mode ("Line0" by default, the GenICam name).
  void set_trigger_line(std::string line) { trigger_line_ = std::move(line); }
  /// Sets the camera's PixelFormat to one behind `format` that it lists; DeviceError naming what it lists.
  void set_pixel_format(PixelFormat format);
  /// The Aravis camera, for device features this interface does not carry (a fake camera's trigger source).
  [[nodiscard]] ArvCamera* native() { return camera_; }

 private:
  void create_stream();
  void destroy_stream();

  std::string device_id_;
  std::string model_;
  int buffers_;
  const HostClock& clock_;
  ArvCamera* camera_ = nullptr;
  ArvStream* stream_ = nullptr;
  bool gige_ = false;
  bool running_ = false;
  std::unique_ptr<AravisControlLostWatch> control_lost_;
  std::string trigger_line_ = "Line0";
  FrameIdUnwrapper gige_ids_{1, 65535};
  DropCounter drops_;
  bool host_time_stamps_ = false;  // GevTimestampTickFrequency 0: Aravis stamps with the host's clock
  std::deque<Frame> queue_;
  FrameCounters counters_;
};

}  // namespace timerig::drivers::camera
