#pragma once
// The camera-latency record's `results` (documented as $defs/camera_latency_results in the schema),
// its measurements, its calibration values and its plot views.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "core/record/record.hpp"
#include "core/stats/latency_histogram.hpp"
#include "procedures/camera_latency/timing_fit.hpp"

namespace timerig::procedures::camera_latency {

struct ResultsInput {
  std::string model;
  bool rolling = false;
  Estimate exposure_us;
  Estimate line_time_us;
  Estimate stamp_to_measure_us;
  std::vector<double> measure_to_arrival_us;  ///< one per frame
  const stats::LatencyHistogram& histogram;
  const std::vector<FlashObservation>& observations;
  std::uint64_t dropped = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t incomplete = 0;
  std::size_t flashes_fired = 0;
  cv::Rect led_roi;
  std::string stamp_meaning;
  std::optional<double> band_residual_us;
  double centre_row = 0.0;
  double led_shared_sigma_us = 0.0;  ///< the flash times' error shared by every flash (in the sigmas)
};

void write_results(record::Record& record, const ResultsInput& in);

}  // namespace timerig::procedures::camera_latency
