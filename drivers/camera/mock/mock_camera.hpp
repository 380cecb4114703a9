#pragma once
// A behavioural camera on the simulated clock. Its truth model:
//   row r of frame k exposes over [S_k + r*line_time, S_k + r*line_time + exposure]
//   (line_time 0 for a global shutter); S_k advances by the frame period in free run, or follows a
//   trigger (an edge of the trigger input, or a software trigger) by the trigger delay;
//   end_of_readout = the end of the last row's exposure;
//   t_measure = the exposure midpoint of the centre row (row (height-1)/2);
//   the driver stamp is taken on the host clock at start of exposure or end of readout, plus
//   stamp_offset; the embedded camera stamp is start of exposure on the camera's own oscillator;
//   host arrival = end_of_readout + the sum of the pipeline stages, each drawn independently.
// Each row's pixels integrate the LED wire's light over that row's exposure window (mock_sensor.hpp),
// so a short pulse lights exactly the band of rows that were exposing, with partial brightness at
// partial overlap; frames are delivered in the bench's `pixel_format` (frame_encoder.hpp).

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/sim/oscillator.hpp"
#include "core/sim/sim_world.hpp"
#include "drivers/camera/frame_encoder.hpp"
#include "drivers/camera/frame_id_unwrapper.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/mock/mock_camera_params.hpp"

namespace timerig::drivers::camera {

/// Ground truth of one frame, for tests only: the procedure never reads it.
struct MockFrameTruth {
  std::uint64_t id = 0;
  SimTime start_of_exposure;
  SimTime end_of_readout;
  SimTime measure;
  SimTime arrival;
  bool dropped = false;
};

class MockCamera final : public FrameSource {
 public:
  MockCamera(MockCameraParams params, sim::SimWorld& world);
  ~MockCamera() override;

  [[nodiscard]] std::string name() const override { return "mock"; }
  [[nodiscard]] std::string model() const override { return params_.model; }
  void start() override;
  void stop() override;
  void pump(Duration /*max_wait*/) override {}
  std::vector<Frame> take_frames() override;
  [[nodiscard]] FrameCounters counters() const override { return counters_; }

  void set_exposure(Duration exposure) override;
  void set_gain(double gain) override;
  void set_frame_rate(double fps) override;
  void set_trigger_mode(TriggerMode mode) override;
  void software_trigger() override;
  [[nodiscard]] std::vector<TriggerSource> trigger_sources() const override;
  void set_trigger_input(const TriggerInput& input) override;
  void set_roi(const Roi& roi) override;
  [[nodiscard]] std::optional<Duration> exposure() const override { return params_.exposure; }
  [[nodiscard]] std::optional<double> frame_rate() const override { return params_.fps; }

  // --- test-only truth accessors ---
  [[nodiscard]] const std::vector<MockFrameTruth>& truth_frames() const { return truth_; }
  [[nodiscard]] const MockCameraParams& truth_params() const { return params_; }
  /// t_measure - driver stamp, the same for every frame.
  [[nodiscard]] Duration truth_stamp_to_measure() const;
  /// t_measure -> end of readout; add the pipeline sum for t_measure -> arrival.
  [[nodiscard]] Duration truth_measure_to_readout_end() const;

 private:
  [[nodiscard]] Duration period() const { return from_seconds(1.0 / params_.fps); }
  [[nodiscard]] Duration readout_span() const { return params_.line_time * (params_.height - 1) + params_.exposure; }
  void schedule_free_run(SimTime start);
  /// A trigger at `t`: the exposure starts a delay later, and the camera latches `t` in its clock.
  void trigger_exposure(SimTime t);
  void begin_exposure(SimTime start, std::optional<CameraTime> latch = std::nullopt);
  void finish_readout(std::uint64_t index, SimTime start, Duration exposure, std::optional<CameraTime> latch);

  MockCameraParams params_;
  sim::SimWorld& world_;
  sim::SimLine* led_;
  sim::Rng phase_rng_;
  sim::Rng pipeline_rng_;
  sim::Rng drop_rng_;
  sim::Rng trigger_rng_;
  cv::RNG noise_rng_;
  FrameEncoder encoder_;
  sim::Oscillator clock_;
  TriggerMode mode_ = TriggerMode::free_run;
  TriggerActivation activation_ = TriggerActivation::rising_edge;
  double trigger_level_ = 0.0;
  double gain_ = 1.0;
  std::optional<Roi> roi_;
  bool running_ = false;
  std::uint64_t generation_ = 0;  // bumps on stop/start so stale free-run events fall silent
  std::uint64_t next_index_ = 0;
  std::optional<SimTime> busy_until_;
  std::deque<Frame> queue_;
  FrameCounters counters_;
  DropCounter drops_;
  std::vector<MockFrameTruth> truth_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace timerig::drivers::camera
