#pragma once
// The simulated camera of a trigger-sync bench (the trigger itself is fired by the bench's rig,
// through its host driver, on sim::rig_output_line(N)):
// a camera in hardware-trigger mode on that wire. Its embedded clock is an
//    Oscillator (`camera.mock.clock: {offset_s, drift_ppm}`); on each rising edge it latches the
//    trigger in its clock (GenICam frame-trigger event), starts the exposure after a delay with
//    jitter (`camera.mock.trigger: {delay_us, jitter_us, latch_jitter_us}`), numbers the frame, and
//    delivers it after exposure and transfer, unless the frame is dropped (`drop_prob`). A trigger
//    that comes while the sensor is still busy is ignored, as real sensors do.

#include <optional>
#include <vector>

#include "core/config/bench.hpp"
#include "core/sim/oscillator.hpp"
#include "core/sim/sim_world.hpp"
#include "procedures/trigger_sync/frame_matching.hpp"

namespace timerig::trigger_sync {

struct SimCameraParams {
  std::string model = "mock-camera";
  sim::OscillatorParams clock;
  Duration exposure = microseconds(4000);
  Duration trigger_delay = microseconds(18);
  Duration trigger_jitter = nanoseconds(500);
  Duration latch_jitter = nanoseconds(100);
  Duration transfer_min = microseconds(1500);
  Duration transfer_max = microseconds(4000);
  double drop_prob = 0.0;
  /// Busy time after a trigger: exposure plus readout (a trigger inside it is ignored).
  Duration busy = microseconds(12000);

  /// Reads the `camera:` section (driver: mock), taking only the keys the trigger model needs.
  static SimCameraParams parse(const config::DeviceConfig& camera);
};

/// Ground truth of one exposure, for tests.
struct ExposureTruth {
  SimTime trigger;
  SimTime exposure_start;
  bool delivered = false;
};

class SimTriggeredCamera {
 public:
  SimTriggeredCamera(sim::SimWorld& world, SimCameraParams params, int trigger_channel);
  std::vector<TriggeredFrame> take_frames() { return std::exchange(frames_, {}); }
  [[nodiscard]] const std::vector<ExposureTruth>& truth() const { return truth_; }
  [[nodiscard]] sim::Oscillator& clock() { return clock_; }
  [[nodiscard]] const SimCameraParams& params() const { return params_; }

 private:
  void on_trigger(SimTime t);
  sim::SimWorld& world_;
  SimCameraParams params_;
  sim::Oscillator clock_;
  sim::Rng rng_;
  double last_level_ = 0.0;
  std::optional<SimTime> busy_until_;
  std::uint64_t next_frame_id_ = 1;
  std::vector<TriggeredFrame> frames_;
  std::vector<ExposureTruth> truth_;
};

}  // namespace timerig::trigger_sync
