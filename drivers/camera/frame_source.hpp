#pragma once
// One interface for every camera backend (V4L2, Aravis, libcamera, the mock): start/stop, frames as
// they arrive, and the controls a timing procedure needs. A procedure lets time pass through its
// Runtime; real backends do their I/O in pump() (the session registers it with Runtime::add_pump),
// the mock produces frames from events of the simulated world. Either way take_frames() never
// blocks.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "drivers/camera/frame.hpp"
#include "drivers/camera/stream_settings.hpp"

namespace timerig::drivers::camera {

enum class TriggerMode {
  free_run,  ///< the camera's own frame clock
  software,  ///< one exposure per software_trigger()
  line,      ///< one exposure per edge on the selected trigger input (line0 unless set_trigger_input says)
};

/// Where a triggered exposure's trigger comes from: a register the host writes, or an input line
/// (GenICam's Line0..Line3).
enum class TriggerSource { software, line0, line1, line2, line3 };
/// Which edge of an input line starts an exposure.
enum class TriggerActivation { rising_edge, falling_edge };

struct TriggerInput {
  TriggerSource source = TriggerSource::line0;
  TriggerActivation activation = TriggerActivation::rising_edge;
};

/// "software", "line0".."line3" (the bench's `trigger:` spelling).
std::string to_string(TriggerSource source);
std::string to_string(TriggerActivation activation);

struct Roi {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
};

/// Counters since start(): what the backend delivered and what it reported lost.
struct FrameCounters {
  std::uint64_t delivered = 0;
  std::uint64_t incomplete = 0;  ///< delivered with missing data (packet loss)
  std::uint64_t failed = 0;      ///< buffers the backend returned without usable data (timeouts, aborted)
  std::uint64_t dropped = 0;     ///< frames the device counted but never delivered (frame-number gaps)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// The camera model, the key of its per-model calibration.
  [[nodiscard]] virtual std::string model() const = 0;

  virtual void start() = 0;
  virtual void stop() = 0;
  /// Real backends: moves frames from the device into the queue, waiting at most `max_wait`.
  virtual void pump(Duration max_wait) = 0;
  /// Frames that arrived since the last call, in arrival order.
  virtual std::vector<Frame> take_frames() = 0;
  [[nodiscard]] virtual FrameCounters counters() const = 0;
  /// What the device delivers as configured (format, size, stride, rate), read back from it.
  [[nodiscard]] virtual std::optional<StreamSettings> settings() const { return std::nullopt; }

  // Controls. Each throws DeviceError when the device refuses the value or lacks the control.
  virtual void set_exposure(Duration exposure) = 0;
  virtual void set_gain(double gain) = 0;
  virtual void set_frame_rate(double fps) = 0;
  virtual void set_trigger_mode(TriggerMode mode) = 0;
  virtual void software_trigger() = 0;
  /// The trigger sources this camera has; none for a camera that only free-runs.
  [[nodiscard]] virtual std::vector<TriggerSource> trigger_sources() const { return {}; }
  /// One exposure per trigger from `input` from now on (trigger mode on). DeviceError for a source
  /// the camera does not have.
  virtual void set_trigger_input(const TriggerInput& input) {
    (void)input;
    throw DeviceError(name() + ": this camera has no trigger input (it only free-runs)");
  }
  virtual void set_roi(const Roi& roi) = 0;
  [[nodiscard]] virtual std::optional<Duration> exposure() const = 0;
  [[nodiscard]] virtual std::optional<double> frame_rate() const = 0;
};

}  // namespace timerig::drivers::camera
