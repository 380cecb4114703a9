#pragma once
// The sensor timing model from LED observations, pure arithmetic (no devices, no clocks).
//
// One observation is one short flash seen in one frame: tau = flash centre - the frame's driver
// stamp, and the row profile of the light the frame collected from it.
//
// Rolling shutter: row r of a frame exposes over [c + r*L, c + r*L + E] after the stamp. A flash
// lights the rows whose window contains it; the light-weighted centroid row of the band is the row
// whose window is centred on the flash, so tau = (c + E/2) + L * centroid: a straight line over
// flashes at random phase, whose slope is the line time and whose value at the centre row is the
// stamp -> t_measure offset. Summed over the band, the light is gain * width * E / L, and a fully
// lit row holds gain * width: E = L * sum / plateau. The fully lit rows are those whose window holds
// the whole flash, |row - centroid| <= (E - w) / 2L; the rows of the band's sloped edges, w / L
// each side, hold less.
//
// Global shutter: every row shares [c, c + E]. A flash straddling an edge delivers the fraction of
// its width inside the window, which places that edge to a fraction of the pulse width: the start
// edge at t + w(1 - f), the end edge at t + f w (t = the flash's rising edge after the stamp). An
// edge no flash straddled lies between the nearest fired flash phases on either side of it. There
// is no line time to measure.
//
// The flash times carry two errors: each flash's own (jitter, in the scatter the sigmas come from)
// and one shared by all of them (the LED's clock model, e.g. a rig's clock sync), which averaging
// does not reduce. It moves every edge alike: it is added once to the stamp -> t_measure offset and
// cancels from the exposure and the line time, which are differences of edges measured over the
// same span of time. That shared error wanders (a rig's sync by a few us over seconds): it cancels
// from a difference of edges only between flashes fired close together, so a global shutter's
// exposure with a shared error is the mean of start/end straddle pairs matched by firing time.

#include <array>
#include <optional>
#include <vector>

namespace timerig::procedures::camera_latency {

struct Estimate {
  double value = 0.0;
  double sigma = 0.0;  ///< one sigma
};

struct FlashObservation {
  double tau_us = 0.0;  ///< flash centre - driver stamp
  /// When the flash fired, from an origin common to the run: flashes fired close together share
  /// more of the LED clock model's wander (a rig's sync) than flashes fired far apart.
  double time_us = 0.0;
  double width_us = 0.0;  ///< flash width
  double centroid_row = 0.0;
  double band_sum = 0.0;  ///< DN-rows
  double plateau = 0.0;   ///< DN of a fully lit row, roughly (Band::plateau)
  /// The light of the band's rows (the rows band_sum adds), the first at row rows_first.
  long rows_first = 0;
  std::vector<float> rows;
  double light = 0.0;            ///< mean over all region rows, DN
  double shared_sigma_us = 0.0;  ///< the part of the flash time's error shared by every flash
  bool touches_edge = false;     ///< the band reaches the region's first or last row
  bool spans_region = false;     ///< the band covers every row of the region
};

struct RollingFit {
  Estimate line_time_us;
  Estimate exposure_us;
  Estimate stamp_to_measure_us;
  double residual_us = 0.0;
  int used = 0;
};

struct GlobalFit {
  Estimate exposure_us;
  Estimate start_us;  ///< exposure start after the stamp
  Estimate stamp_to_measure_us;
  int start_edges = 0;  ///< flashes straddling the start edge
  int end_edges = 0;
  /// Where each edge can be (after the stamp): its bracket, or +-3 sigma of its straddles.
  std::array<double, 2> start_range_us{};
  std::array<double, 2> end_range_us{};
};

/// The rising edge of every fired flash after the frame stamp, modulo the frame period (lit or not):
/// the phases that bracket an exposure edge no flash straddled.
struct FlashPhases {
  std::vector<double> rise_us;
  double period_us = 0.0;
};

/// nullopt with fewer than 8 observations clear of the region's edges. `dark_row_sigma_dn`: the
/// standard error of each row of the dark profile subtracted from the frames (the row noise over
/// the square root of the dark frames averaged), shared by every flash; 0 for observations with no
/// dark reference.
std::optional<RollingFit> fit_rolling(const std::vector<FlashObservation>& obs, double centre_row,
                                      double dark_row_sigma_dn = 0.0);

/// nullopt when no flash was fully inside the exposure.
std::optional<GlobalFit> fit_global(const std::vector<FlashObservation>& obs, const FlashPhases& phases);

/// The root mean square of the observations' shared flash-time sigma.
double shared_sigma_us(const std::vector<FlashObservation>& obs);

/// The fraction of a full flash each observation collected (global shutter), from the brightest ones.
double full_flash_light(const std::vector<FlashObservation>& obs);

}  // namespace timerig::procedures::camera_latency
