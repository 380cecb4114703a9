#include "procedures/camera_latency/camera_latency.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <opencv2/core.hpp>

#include "core/errors.hpp"
#include "core/stats/latency_histogram.hpp"
#include "drivers/camera/intensity_reader.hpp"
#include "procedures/camera_latency/led_detector.hpp"
#include "procedures/camera_latency/results.hpp"
#include "procedures/camera_latency/timing_fit.hpp"
#include "procedures/conditions/conditions.hpp"

namespace timerig::procedures::camera_latency {

using drivers::FiredPulse;
using drivers::camera::Frame;
using drivers::camera::FrameSource;

Options options_from_bench(const config::Bench& bench, int flashes) {
  Options o;
  if (const auto procs = bench.root().optional_child("procedures")) {
    if (const auto node = procs->optional_child("camera_latency")) {
      node->expect_map();
      node->expect_keys({"pulse_us", "flash_spacing_frames", "phase_sweep", "sweep_flashes", "dark_frames", "flashes"});
      o.flashes = static_cast<int>(node->integer_or("flashes", o.flashes, config::Range::between(10, 1000000)));
      o.pulse = from_microseconds(node->number_or("pulse_us", 200.0, config::Range::between(1.0, 1e5)));
      o.flash_spacing_frames = static_cast<int>(
          node->integer_or("flash_spacing_frames", o.flash_spacing_frames, config::Range::between(3, 100)));
      o.phase_sweep = node->boolean_or("phase_sweep", o.phase_sweep);
      o.sweep_flashes =
          static_cast<int>(node->integer_or("sweep_flashes", o.sweep_flashes, config::Range::between(4, 10000)));
      o.dark_frames = static_cast<int>(node->integer_or("dark_frames", o.dark_frames, config::Range::between(2, 1000)));
    }
  }
  if (flashes > 0) {
    o.flashes = flashes;
  }
  return o;
}

namespace {

/// A measurement failure the operator can act on; ends the procedure with a clear record error.
class LedFailure : public DeviceError {
 public:
  explicit LedFailure(const std::string& what) : DeviceError(what, false) {}
};

struct FrameInfo {
  std::uint64_t id = 0;
  HostTime stamp;
  HostTime arrival;
  bool incomplete = false;
  std::optional<Band> band;
  double light = 0.0;
};

struct FrameClock {
  HostTime origin;
  std::uint64_t origin_id = 0;
  double period_ns = 0.0;
  [[nodiscard]] HostTime predict(std::uint64_t id) const {
    const double dt = (static_cast<double>(id) - static_cast<double>(origin_id)) * period_ns;
    return origin + Duration{static_cast<std::int64_t>(std::llround(dt))};
  }
};

FrameClock fit_frame_clock(const std::vector<FrameInfo>& frames) {
  // Least squares of stamp against id, anchored at the first frame so the numbers stay small.
  FrameClock clock;
  clock.origin = frames.front().stamp;
  clock.origin_id = frames.front().id;
  double sx = 0;
  double sy = 0;
  double sxx = 0;
  double sxy = 0;
  const double n = static_cast<double>(frames.size());
  for (const auto& f : frames) {
    const double x = static_cast<double>(f.id - clock.origin_id);
    const double y = static_cast<double>((f.stamp - clock.origin).count());
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double den = n * sxx - sx * sx;
  clock.period_ns = den > 0 ? (n * sxy - sx * sy) / den : 0.0;
  const double intercept = (sy - clock.period_ns * sx) / n;
  clock.origin = clock.origin + Duration{static_cast<std::int64_t>(std::llround(intercept))};
  return clock;
}

/// 0 .. n-1 in the order of their bit-reversed binary digits (the van der Corput sequence,
/// skipping values >= n): every run of consecutive values is spread evenly over the sequence.
std::vector<int> bit_reversed_order(int n) {
  int bits = 0;
  while ((1 << bits) < n) {
    ++bits;
  }
  std::vector<int> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < (1 << bits); ++k) {
    int r = 0;
    for (int b = 0; b < bits; ++b) {
      r |= ((k >> b) & 1) << (bits - 1 - b);
    }
    if (r < n) {
      out.push_back(r);
    }
  }
  return out;
}

class Run {
 public:
  Run(Session& session, FrameSource& camera, drivers::PulseOutput& led, const Options& options)
      : session_(session),
        rt_(session.runtime()),
        camera_(camera),
        led_(led),
        options_(options),
        rng_(sim::Rng::stream(session.seed(), "camera_latency.phase")),
        record_(kProcedureName, kProcedureVersion, session.provenance()) {}

  record::Record execute();

 private:
  void collect();
  FrameInfo frame_info(const Frame& frame);
  void process(const Frame& frame);
  void measure_profile(FrameInfo& info);
  void unreadable(FrameInfo& info, const drivers::camera::FrameDataError& e);
  void wait_for_frames(std::size_t count, Duration timeout);
  /// A stop ends the phase in hand (and the run) with what it has.
  void throw_if_stopped() const {
    if (rt_.stop_requested()) {
      throw Interrupted("stopped during camera-latency");
    }
  }
  void wait_for_stamp_after(HostTime t, Duration timeout);
  void phase_frame_clock();
  void phase_locate();
  void flash_at(HostTime at);
  void phase_flashes();
  void phase_sweep();
  std::vector<FlashObservation> observations();
  FlashPhases flash_phases();
  void analyse();
  [[nodiscard]] double period_us() const { return clock_.period_ns * 1e-3; }

  Session& session_;
  Runtime& rt_;
  FrameSource& camera_;
  drivers::PulseOutput& led_;
  Options options_;
  sim::Rng rng_;
  record::Record record_;

  drivers::camera::IntensityReader intensity_;
  // The light of the frames before the LED is located, as images: holding the frames themselves
  // would keep a real device's few buffers from being queued again.
  std::vector<cv::Mat> early_;
  std::size_t unreadable_ = 0;
  std::string first_unreadable_;
  std::vector<FrameInfo> frames_;
  std::vector<FiredPulse> fired_;
  std::size_t dark_count_ = 0;
  FrameClock clock_;
  cv::Rect roi_;
  std::vector<float> dark_profile_;
  std::vector<float> profile_;
  double high_ = 0;
  double low_ = 0;
  double dark_row_sigma_ = 0;  // standard error of a row of dark_profile_, DN
  double e_end_hi_us_ = 0;     // upper bound of stamp -> end of the last row's exposure
  std::size_t first_flash_frame_ = 0;
  std::size_t locate_frame_count_ = 0;
  int sensor_height_ = 0;
  bool rolling_ = false;
  std::string stamp_meaning_ = "unknown";
  std::optional<RollingFit> rolling_fit_;
  std::optional<GlobalFit> global_fit_;
};

void Run::collect() {
  for (auto& frame : camera_.take_frames()) {
    if (roi_.area() > 0) {
      process(frame);
      continue;
    }
    FrameInfo info = frame_info(frame);
    try {
      early_.push_back(intensity_.image(frame));
    } catch (const drivers::camera::FrameDataError& e) {
      early_.emplace_back();
      unreadable(info, e);
    }
    frames_.push_back(info);
  }
  for (auto& p : led_.take_fired()) {
    fired_.push_back(p);
  }
}

FrameInfo Run::frame_info(const Frame& frame) {
  FrameInfo info;
  info.id = frame.id;
  info.stamp = frame.driver_stamp.value_or(frame.arrival);
  stamp_meaning_ = frame.driver_stamp ? drivers::camera::to_string(frame.stamp_meaning) : "arrival";
  info.arrival = frame.arrival;
  info.incomplete = frame.incomplete;
  sensor_height_ = frame.height;
  return info;
}

void Run::process(const Frame& frame) {
  FrameInfo info = frame_info(frame);
  if (!frame.incomplete) {
    try {
      intensity_.row_profile(frame, roi_, profile_);
      measure_profile(info);
    } catch (const drivers::camera::FrameDataError& e) {
      unreadable(info, e);
    }
  }
  frames_.push_back(info);
}

void Run::unreadable(FrameInfo& info, const drivers::camera::FrameDataError& e) {
  // A payload the reader cannot make sense of is a lost frame, not the end of the run.
  info.incomplete = true;
  if (unreadable_++ == 0) {
    first_unreadable_ = e.what();
    spdlog::warn("camera-latency: {}", e.what());
  }
}

void Run::measure_profile(FrameInfo& info) {
  double sum = 0;
  for (std::size_t i = 0; i < profile_.size(); ++i) {
    profile_[i] -= dark_profile_[i];
    sum += profile_[i];
  }
  info.light = sum / static_cast<double>(profile_.size());
  info.band = find_band(profile_, high_, low_);
  if (info.band) {
    info.band->centroid += roi_.y;
    info.band->rows_first += roi_.y;
  }
}

void Run::wait_for_frames(std::size_t count, Duration timeout) {
  const HostTime deadline = rt_.now() + timeout;
  while (frames_.size() < count && rt_.now() < deadline && !rt_.stop_requested()) {
    rt_.wait_for(milliseconds(5));
    collect();
  }
  throw_if_stopped();
  if (frames_.size() < count) {
    throw DeviceError(fmt::format("camera-latency: the camera delivered {} frame(s) in {} s, expected {}",
                                  frames_.size(), to_seconds(timeout), count));
  }
}

void Run::wait_for_stamp_after(HostTime t, Duration timeout) {
  const HostTime deadline = rt_.now() + timeout;
  while (rt_.now() < deadline && !rt_.stop_requested()) {
    rt_.wait_for(milliseconds(5));
    collect();
    if (!frames_.empty() && frames_.back().stamp > t) {
      return;
    }
  }
  throw_if_stopped();
}

void Run::phase_frame_clock() {
  camera_.start();
  if (const auto settings = camera_.settings()) {
    record_.provenance().device_settings["camera"] = drivers::camera::to_json(*settings);
  }
  wait_for_frames(static_cast<std::size_t>(options_.dark_frames) + 4, seconds(5));
  clock_ = fit_frame_clock(frames_);
  if (clock_.period_ns <= 0) {
    throw DeviceError("camera-latency: driver stamps do not advance with the frame id");
  }
  dark_count_ = frames_.size();
}

void Run::phase_locate() {
  const Duration period{static_cast<std::int64_t>(clock_.period_ns)};
  const Duration long_pulse = period * 3;
  const HostTime f0 = rt_.now() + led_.lead_time() + period * 2 + period / 3;
  led_.schedule(f0, long_pulse);
  wait_for_stamp_after(f0 + long_pulse + period * 3, seconds(5));

  // The dark reference: the frames before any light.
  const cv::Mat* any = nullptr;
  for (const auto& image : early_) {
    any = image.empty() ? any : &image;
  }
  if (any == nullptr) {
    throw DeviceError(fmt::format("camera-latency: no frame could be read: {}", first_unreadable_));
  }
  cv::Mat acc = cv::Mat::zeros(any->size(), CV_32F);
  std::size_t dark_used = 0;
  for (std::size_t i = 0; i < dark_count_; ++i) {
    if (!early_[i].empty() && early_[i].size() == acc.size()) {
      acc += early_[i];
      ++dark_used;
    }
  }
  if (dark_used < 2) {
    throw DeviceError(fmt::format("camera-latency: only {} of the {} dark frames could be read: {}", dark_used,
                                  dark_count_, first_unreadable_));
  }
  acc /= static_cast<double>(dark_used);
  cv::Mat dark8;
  acc.convertTo(dark8, CV_8U);
  std::size_t brightest = dark_count_;
  double best = -1;
  for (std::size_t i = dark_count_; i < early_.size(); ++i) {
    if (early_[i].size() != acc.size()) {
      continue;
    }
    const double m = cv::mean(early_[i])[0];
    if (m > best) {
      best = m;
      brightest = i;
    }
  }
  if (brightest >= early_.size()) {
    throw LedFailure("no frame arrived after the locating flash");
  }
  cv::Mat lit8;
  early_[brightest].convertTo(lit8, CV_8U);
  const auto where = locate_led(dark8, lit8, 12.0);
  if (!where) {
    throw LedFailure(fmt::format(
        "the LED was never seen: a {} ms flash brightened no pixel by 12 DN (check the LED wiring, its aim and "
        "`led:` in the bench)",
        to_milliseconds(long_pulse)));
  }
  roi_ = where->roi;

  // Dark profile and the row noise, then every frame so far through the detector.
  std::vector<std::vector<float>> dark_profiles;
  for (std::size_t i = 0; i < dark_count_; ++i) {
    if (early_[i].size() != acc.size()) {
      continue;
    }
    std::vector<float> p;
    row_profile(early_[i], roi_, p);
    dark_profiles.push_back(std::move(p));
  }
  dark_profile_.assign(static_cast<std::size_t>(roi_.height), 0.0F);
  for (const auto& p : dark_profiles) {
    for (std::size_t r = 0; r < p.size(); ++r) {
      dark_profile_[r] += p[r] / static_cast<float>(dark_profiles.size());
    }
  }
  std::vector<double> deviations;
  for (const auto& p : dark_profiles) {
    for (std::size_t r = 0; r < p.size(); ++r) {
      deviations.push_back(std::abs(p[r] - dark_profile_[r]));
    }
  }
  std::nth_element(deviations.begin(), deviations.begin() + static_cast<std::ptrdiff_t>(deviations.size() / 2),
                   deviations.end());
  const double dark_n = static_cast<double>(dark_profiles.size());
  const double sigma = 1.4826 * deviations[deviations.size() / 2] * std::sqrt(dark_n / std::max(1.0, dark_n - 1.0));
  // Every frame's profile has the dark profile taken off: its rows' own error, the row noise over
  // the frames averaged, is one and the same in every flash.
  dark_row_sigma_ = sigma / std::sqrt(dark_n);
  high_ = std::max(8.0 * sigma, 1.5);
  low_ = std::max(3.0 * sigma, 0.5);
  for (std::size_t i = 0; i < early_.size() && i < frames_.size(); ++i) {
    if (early_[i].size() == acc.size() && !frames_[i].incomplete) {
      row_profile(early_[i], roi_, profile_);
      measure_profile(frames_[i]);
    }
  }
  early_.clear();

  // The first frame the long flash reached bounds the stamp -> end-of-last-row lag from above.
  std::optional<std::size_t> first_lit;
  for (std::size_t i = dark_count_; i < frames_.size(); ++i) {
    if (frames_[i].band) {
      first_lit = i;
      break;
    }
  }
  if (!first_lit) {
    throw LedFailure("the LED was seen in one frame but its region shows no band (flickering light source?)");
  }
  // The frame received before it was dark (a dropped frame between them may not have been).
  const HostTime before = frames_[*first_lit - 1].stamp;
  e_end_hi_us_ = to_microseconds(f0 - before);
  locate_frame_count_ = frames_.size();
  spdlog::debug("camera-latency: LED at {}x{}+{}+{}, row noise {:.2f} DN, stamp->readout end < {:.0f} us", roi_.width,
                roi_.height, roi_.x, roi_.y, sigma, e_end_hi_us_);
}

void Run::flash_at(HostTime at) {
  const Duration period{static_cast<std::int64_t>(clock_.period_ns)};
  rt_.wait_until(at - led_.lead_time() - period / 4);
  collect();
  led_.schedule(at, options_.pulse);
}

void Run::phase_flashes() {
  first_flash_frame_ = frames_.size();
  clock_ = fit_frame_clock(frames_);
  const Duration period{static_cast<std::int64_t>(clock_.period_ns)};
  std::uint64_t target = frames_.back().id + 3;
  HostTime last{};
  for (int j = 0; j < options_.flashes && !rt_.stop_requested(); ++j) {
    HostTime at = clock_.predict(target) + from_seconds(rng_.uniform(0.0, 1.0) * clock_.period_ns * 1e-9);
    while (at < rt_.now() + led_.lead_time() + period / 2) {
      target += static_cast<std::uint64_t>(options_.flash_spacing_frames);
      at = clock_.predict(target) + from_seconds(rng_.uniform(0.0, 1.0) * clock_.period_ns * 1e-9);
    }
    flash_at(at);
    last = at;
    target += static_cast<std::uint64_t>(options_.flash_spacing_frames);
  }
  wait_for_stamp_after(last + from_microseconds(e_end_hi_us_) + period * 2, seconds(5));
}

void Run::phase_sweep() {
  // Pulses stepped across each exposure edge found so far, so that many straddle it.
  const auto coarse = fit_global(observations(), flash_phases());
  if (!coarse) {
    return;
  }
  clock_ = fit_frame_clock(frames_);
  const double w = to_microseconds(options_.pulse);
  const Duration period{static_cast<std::int64_t>(clock_.period_ns)};
  std::uint64_t target = frames_.back().id + 3;
  HostTime last{};
  // A flash straddles an edge at S when it rises in (S - w, S): the sweep's rises cover that for
  // every S the coarse fit left possible, a tenth of the pulse beyond on either side. The two
  // edges' flashes alternate, and the steps are taken in bit-reversed order rather than from one
  // end of the range to the other: only the steps within a pulse width of an edge straddle it, and
  // where an edge lies in its range is not known, so in stepping order the two edges' straddling
  // flashes would come in two separate stretches of the sweep (seconds apart) and see different
  // values of the LED clock model's wander (a rig's sync), which does not cancel from the
  // exposure, their difference. In bit-reversed order any stretch of steps is spread evenly over
  // the whole sweep: both edges' straddles sample the same times, and the wander left between
  // them varies from flash to flash and shows in their scatter.
  const std::array<std::array<double, 2>, 2> ranges = {coarse->start_range_us, coarse->end_range_us};
  double half = 0;
  for (const auto& range : ranges) {
    half = std::max(half, 0.5 * (range[1] - range[0]) + 0.6 * w);
  }
  const std::vector<int> order = bit_reversed_order(options_.sweep_flashes);
  for (int i = 0; i < options_.sweep_flashes && !rt_.stop_requested(); ++i) {
    for (const auto& range : ranges) {
      const double frac = (order[static_cast<std::size_t>(i)] + 0.5) / options_.sweep_flashes;
      const double centre = 0.5 * (range[0] + range[1]) - 0.5 * w;
      const double rise = centre - half + frac * 2 * half;
      HostTime at = clock_.predict(target) + from_microseconds(rise);
      while (at < rt_.now() + led_.lead_time() + period / 2) {
        target += static_cast<std::uint64_t>(options_.flash_spacing_frames);
        at = clock_.predict(target) + from_microseconds(rise);
      }
      flash_at(at);
      last = at;
      target += static_cast<std::uint64_t>(options_.flash_spacing_frames);
    }
  }
  wait_for_stamp_after(last + from_microseconds(e_end_hi_us_) + period * 2, seconds(5));
}

std::vector<FlashObservation> Run::observations() {
  std::vector<FlashObservation> out;
  std::sort(fired_.begin(), fired_.end(), [](const auto& a, const auto& b) { return a.fired < b.fired; });
  std::size_t lit = 0;
  std::size_t unexplained = 0;
  std::size_t saturated = 0;
  const double dark_level = dark_profile_.empty() ? 0.0 : dark_profile_[dark_profile_.size() / 2];
  const Duration spacing{static_cast<std::int64_t>(clock_.period_ns * (options_.flash_spacing_frames - 1))};
  for (std::size_t i = first_flash_frame_; i < frames_.size(); ++i) {
    const auto& f = frames_[i];
    if (!f.band) {
      continue;
    }
    ++lit;
    const HostTime bound = f.stamp + from_microseconds(e_end_hi_us_);
    auto it = std::upper_bound(fired_.begin(), fired_.end(), bound,
                               [](HostTime t, const FiredPulse& p) { return t < p.fired; });
    if (it == fired_.begin() ||
        bound - std::prev(it)->fired > spacing + Duration{static_cast<std::int64_t>(clock_.period_ns)}) {
      ++unexplained;
      continue;
    }
    const auto& pulse = *std::prev(it);
    if (f.band->plateau + dark_level >= 250.0) {
      ++saturated;
    }
    FlashObservation o;
    o.width_us = to_microseconds(pulse.width);
    o.tau_us = to_microseconds(pulse.fired - f.stamp) + o.width_us / 2;
    o.time_us = to_microseconds(pulse.fired - frames_.front().stamp);
    o.centroid_row = f.band->centroid;
    o.band_sum = f.band->sum;
    o.plateau = f.band->plateau;
    o.rows_first = f.band->rows_first;
    o.rows = f.band->rows;
    o.light = f.light;
    o.shared_sigma_us = to_microseconds(pulse.shared_uncertainty);
    o.touches_edge = f.band->first <= 0 || f.band->last >= roi_.height - 1;
    o.spans_region = f.band->first <= 0 && f.band->last >= roi_.height - 1;
    out.push_back(o);
  }
  const std::size_t considered = frames_.size() - first_flash_frame_;
  if (lit == 0) {
    throw LedFailure(fmt::format("the LED was never seen during {} short flashes of {} us (lengthen pulse_us)",
                                 fired_.size(), to_microseconds(options_.pulse)));
  }
  if (considered > 0 && static_cast<double>(lit) > 0.9 * static_cast<double>(considered)) {
    throw LedFailure(
        fmt::format("the LED was seen in every frame ({} of {}): it is stuck on, or the region holds "
                    "another light",
                    lit, considered));
  }
  if (static_cast<double>(unexplained) > 0.1 * static_cast<double>(lit)) {
    throw LedFailure(
        fmt::format("light in {} of {} lit frames matches no flash: another light or flicker in the "
                    "LED region",
                    unexplained, lit));
  }
  if (static_cast<double>(saturated) > 0.05 * static_cast<double>(out.size())) {
    throw LedFailure(
        fmt::format("the LED saturates the sensor in {} of {} flashes: shorten pulse_us, dim the LED or "
                    "lower the gain",
                    saturated, out.size()));
  }
  return out;
}

FlashPhases Run::flash_phases() {
  // Phases against the frame clock of the whole run (the camera's period in canonical time).
  const FrameClock clock = fit_frame_clock(frames_);
  FlashPhases phases;
  phases.period_us = clock.period_ns * 1e-3;
  for (const auto& p : fired_) {
    if (std::abs(to_microseconds(p.width - options_.pulse)) < 0.5 * to_microseconds(options_.pulse)) {
      phases.rise_us.push_back(std::fmod(to_microseconds(p.fired - clock.origin), phases.period_us));
    }
  }
  return phases;
}

record::Record Run::execute() {
  record_.subject() = {"camera_model", camera_.model(), ""};
  const std::string started = rt_.wall_clock().utc_iso();
  const auto clock_s = [this] { return session_.elapsed_s(); };
  bool ok = record_.phase("frame_clock", clock_s, [this] { phase_frame_clock(); }) &&
            record_.phase("locate", clock_s, [this] { phase_locate(); }) && record_.phase("flashes", clock_s, [this] {
              phase_flashes();
              const auto obs = observations();
              std::size_t spanning = 0;
              for (const auto& o : obs) {
                spanning += o.spans_region ? 1 : 0;
              }
              // A global shutter lights the whole region or nothing; a rolling one lights a band.
              rolling_ = static_cast<double>(spanning) < 0.9 * static_cast<double>(obs.size());
            });
  if (ok && !rolling_ && options_.phase_sweep) {
    ok = record_.phase("phase_sweep", clock_s, [this] { phase_sweep(); });
  }
  if (ok) {
    record_.phase("analyse", clock_s, [this] { analyse(); });
  }
  camera_.stop();
  if (unreadable_ > 0) {
    record_.note(fmt::format("{} frame(s) could not be read and count as incomplete; the first: {}", unreadable_,
                             first_unreadable_));
  }
  session_.finish(record_, started);
  return std::move(record_);
}

void Run::analyse() {
  const auto obs = observations();
  const double centre_row = 0.5 * (sensor_height_ - 1);
  Estimate exposure;
  Estimate line_time;
  Estimate stamp_to_measure;
  if (rolling_) {
    rolling_fit_ = fit_rolling(obs, centre_row, dark_row_sigma_);
    if (!rolling_fit_) {
      throw LedFailure(
          fmt::format("only {} flashes lit a band clear of the frame's edges; at least 8 are needed "
                      "(more --flashes)",
                      obs.size()));
    }
    exposure = rolling_fit_->exposure_us;
    line_time = rolling_fit_->line_time_us;
    stamp_to_measure = rolling_fit_->stamp_to_measure_us;
  } else {
    global_fit_ = fit_global(obs, flash_phases());
    if (!global_fit_) {
      throw LedFailure("no flash fell wholly inside an exposure (more --flashes or a shorter pulse_us)");
    }
    exposure = global_fit_->exposure_us;
    stamp_to_measure = global_fit_->stamp_to_measure_us;
  }

  // t_measure -> arrival of every frame, through the calibrated stamp offset.
  std::vector<double> ages_us;
  stats::LatencyHistogram histogram;
  std::uint64_t dropped = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t incomplete = 0;
  std::optional<std::uint64_t> previous;
  for (const auto& f : frames_) {
    if (previous) {
      if (f.id <= *previous) {
        ++duplicated;
      } else {
        dropped += f.id - *previous - 1;
      }
    }
    previous = previous ? std::max(*previous, f.id) : f.id;
    incomplete += f.incomplete ? 1 : 0;
    const double age = to_microseconds(f.arrival - f.stamp) - stamp_to_measure.value;
    ages_us.push_back(age);
    histogram.add(from_microseconds(age));
  }
  write_results(record_,
                ResultsInput{camera_.model(), rolling_, exposure, line_time, stamp_to_measure, ages_us, histogram, obs,
                             dropped, duplicated, incomplete, fired_.size(), roi_, stamp_meaning_,
                             rolling_fit_ ? std::optional<double>(rolling_fit_->residual_us) : std::nullopt, centre_row,
                             shared_sigma_us(obs)});
}

}  // namespace

record::Record run(Session& session, FrameSource& camera, drivers::PulseOutput& led, const Options& options) {
  procedures::conditions::ConditionsScope conditions(session, "camera-latency");
  auto rec = Run(session, camera, led, options).execute();
  conditions.finish(rec, session.runtime().now());
  return rec;
}

record::Record run(Session& session, const Options& options) {
  // Flashes are placed in canonical time: a rig LED needs a tight sync (bursts of 4 exchanges).
  session.use_rig({.estimator = "robust", .sync = {.rate_hz = 2.0, .burst = 4}});
  return run(session, session.camera(), session.led(), options);
}

}  // namespace timerig::procedures::camera_latency
