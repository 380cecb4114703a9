#pragma once
// `timerig camera-latency`: flashes an LED into the camera and recovers, from the light each row of
// each frame collected, the sensor's timing model and the age of its frames:
//   shutter (global or rolling), exposure, line time, the offset from the driver stamp to the
//   frame's t_measure (exposure midpoint of the centre row), and the histogram of t_measure -> host
//   arrival, each with its uncertainty; dropped and duplicated frames are counted.
//
// Phases: frame_clock (period from the driver stamps, a dark reference), locate (one long pulse:
// the LED's region and the coarse lag from stamp to light), flashes (short pulses at random phase
// against the frame clock), phase_sweep (global shutter: pulses stepped across each exposure edge),
// analyse.
//
// Bench knobs, all optional: `procedures: {camera_latency: {pulse_us, flash_spacing_frames,
// phase_sweep, sweep_flashes, dark_frames}}`.

#include <memory>

#include "core/record/record.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/output/pulse_output.hpp"
#include "session/session.hpp"

namespace timerig::procedures::camera_latency {

struct Options {
  int flashes = 500;
  Duration pulse = microseconds(200);
  int flash_spacing_frames = 4;
  bool phase_sweep = true;
  int sweep_flashes = 60;  ///< per exposure edge
  int dark_frames = 8;
};

/// Options from the bench's `procedures.camera_latency` block; `flashes` > 0 overrides it.
Options options_from_bench(const config::Bench& bench, int flashes);

/// Runs the procedure on the given devices; the record is finished (error set when it failed).
record::Record run(Session& session, drivers::camera::FrameSource& camera, drivers::PulseOutput& led,
                   const Options& options);

/// Builds the bench's camera and LED and runs the procedure.
record::Record run(Session& session, const Options& options);

inline constexpr const char* kProcedureName = "camera_latency";
inline constexpr const char* kProcedureVersion = "1.0.0";

}  // namespace timerig::procedures::camera_latency
