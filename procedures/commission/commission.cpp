#include "procedures/commission/commission.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "core/errors.hpp"
#include "drivers/can/dronecan/esc_link.hpp"
#include "procedures/commission/fopdt_fit.hpp"
#include "procedures/commission/rpm_series.hpp"
#include "procedures/commission/step_plan.hpp"
#include "procedures/commission/telemetry_delay.hpp"
#include "procedures/commission/unit_history.hpp"
#include "procedures/conditions/conditions.hpp"

namespace timerig::procedures::commission {

namespace {

using can::dronecan::EscTelemetry;
using nlohmann::json;

constexpr Duration kCommandPeriod = milliseconds(10);  // RawCommand rate: ESCs disarm without a stream
constexpr Duration kZeroHold = milliseconds(500);      // zero throttle is repeated this long after an abort

/// The tachometer's new rising edges appended to `edges`.
void append_rising(std::vector<drivers::HostEdge>& edges, drivers::HostEdgeSource& tacho) {
  for (auto& e : tacho.take_edges()) {
    if (e.polarity == drivers::Polarity::rising) {
      edges.push_back(std::move(e));
    }
  }
}

}  // namespace

CommissionHardware open_hardware(Session& session, const config::Airframe& airframe) {
  CommissionHardware hw;
  hw.local_node_id = session.can_settings().node_id;
  for (const auto& m : airframe.motors()) {
    hw.blades.push_back(m.blades);
  }
  session.set_airframe(airframe);
  hw.bus = &session.can();
  hw.tachos.resize(airframe.motors().size());
  if (const auto first = airframe.tacho_first_channel()) {
    for (std::size_t k = 0; k < hw.tachos.size(); ++k) {
      hw.tachos[k] = session.input_edges(*first + static_cast<int>(k), hw.tacho_capture);
    }
    hw.rig = session.opened_rig();
    hw.rpm_source = "tachometer";
  }
  return hw;
}

namespace {

using Hardware = CommissionHardware;

struct StepRecord {
  HostTime command;
  HostTime window_end;
  bool up = true;
};

struct MotorRun {
  std::vector<RpmPoint> telemetry;
  std::vector<drivers::HostEdge> edges;
  std::vector<StepRecord> steps;
  std::optional<std::string> abort_reason;
  double max_current_a = 0;
};

// Commands, watches and records one motor at a time while keeping every ESC fed with commands.
class Controller {
 public:
  Controller(Session& session, const config::Airframe& airframe, Hardware& hw)
      : rt_(session.runtime()),
        airframe_(airframe),
        hw_(hw),
        link_(*hw.bus, hw.local_node_id),
        throttle_(static_cast<std::size_t>(max_index(airframe) + 1), 0.0) {}

  // Runs `levels` on motor `k`; each level held `hold` (the first `settle`).
  MotorRun run_motor(std::size_t k, const StepPlan& plan) {
    MotorRun run;
    const auto& motor = airframe_.motors()[k];
    const auto levels = plan.levels();
    motor_started_ = rt_.now();
    last_telemetry_ = std::nullopt;
    over_current_ = std::nullopt;
    current_ = {&run, k};
    for (std::size_t j = 0; j < levels.size() && !run.abort_reason; ++j) {
      const double level = std::clamp(levels[j], airframe_.limits().throttle_min, airframe_.limits().throttle_max);
      const double before = j == 0 ? 0.0 : levels[j - 1];
      throttle_[static_cast<std::size_t>(motor.esc_index)] = level;
      pending_tid_ = link_.next_transfer_id();
      step_on_wire_.reset();
      const HostTime sent = rt_.now();
      send();
      const Duration hold = j == 0 ? plan.settle : plan.hold;
      run.abort_reason = run_for(hold, run);
      if (j > 0) {
        // The step's instant is when its command was on the wire (its echo); without an echo, when sent.
        const HostTime on_wire = step_on_wire_.value_or(sent);
        run.steps.push_back({on_wire, rt_.now(), level > before});
        if (!run.abort_reason) {
          run.abort_reason = check_response(run, plan, before, level);
        }
      }
    }
    throttle_.assign(throttle_.size(), 0.0);
    hold_zero();
    if (const double rpm = last_rpm_; run.abort_reason && rpm > plan.min_response_rpm) {
      *run.abort_reason += fmt::format("; still at {:.0f} rpm after zero throttle was commanded", rpm);
    }
    if (hw_.tachos[k]) {
      append_rising(run.edges, *hw_.tachos[k]);
    }
    current_ = {nullptr, 0};
    return run;
  }

  void hold_zero() {
    throttle_.assign(throttle_.size(), 0.0);
    const HostTime end = rt_.now() + kZeroHold;
    while (rt_.now() < end) {
      send();
      rt_.wait_until_even_if_stopped(std::min(end, rt_.now() + kCommandPeriod));
      poll();
    }
  }

  [[nodiscard]] const can::dronecan::EscLink& link() const { return link_; }

 private:
  static int max_index(const config::Airframe& af) {
    int m = 0;
    for (const auto& motor : af.motors()) {
      m = std::max(m, motor.esc_index);
    }
    return m;
  }

  void send() {
    try {
      link_.command(throttle_);
    } catch (const DeviceError&) {
      // A bus that cannot carry commands cannot carry a zero either: stop where we are.
      throttle_.assign(throttle_.size(), 0.0);
      throw;
    }
  }

  void poll() {
    link_.poll([this](const EscTelemetry& t) {
      if (current_.run == nullptr) {
        return;
      }
      const auto& motor = airframe_.motors()[current_.motor];
      // Only the motor under test is driven; the others are commanded zero and at most coasting down.
      if (t.node_id == motor.esc_node_id) {
        current_.run->max_current_a = std::max(current_.run->max_current_a, t.current_a);
        if (t.current_a > airframe_.limits().max_current_a) {
          over_current_ = fmt::format("over-current: ESC node {} reports {:.1f} A (limit {:.1f} A)", t.node_id,
                                      t.current_a, airframe_.limits().max_current_a);
        }
        // The sample is older than its message by the ESC's delay and the transfer's time on the bus.
        current_.run->telemetry.push_back({t.transfer_start, t.rpm});
        last_telemetry_ = t.received;
        last_rpm_ = t.rpm;
      }
    });
    // Transfer ids wrap every 32 commands: take the step command's echo as soon as it is back.
    if (pending_tid_) {
      if (const auto t = link_.on_wire(*pending_tid_)) {
        step_on_wire_ = t;
        pending_tid_.reset();
      }
    }
    if (current_.run != nullptr && hw_.tachos[current_.motor]) {
      append_rising(current_.run->edges, *hw_.tachos[current_.motor]);
    }
  }

  // Lets `d` pass while commanding and watching; returns why the motor must stop, if it must.
  std::optional<std::string> run_for(Duration d, MotorRun& /*run*/) {
    const HostTime end = rt_.now() + d;
    const Duration timeout = from_milliseconds(airframe_.limits().telemetry_timeout_ms);
    while (rt_.now() < end) {
      rt_.wait_until(std::min(end, rt_.now() + kCommandPeriod));
      poll();
      if (rt_.stop_requested()) {
        return std::string("stopped by the operator (interrupt)");
      }
      if (over_current_) {
        return std::exchange(over_current_, std::nullopt);
      }
      const HostTime since = last_telemetry_.value_or(motor_started_);
      if (rt_.now() - since > timeout) {
        return fmt::format("telemetry lost: no esc.Status from node {} for {:.0f} ms (limit {:.0f} ms)",
                           airframe_.motors()[current_.motor].esc_node_id, to_milliseconds(rt_.now() - since),
                           airframe_.limits().telemetry_timeout_ms);
      }
      send();
    }
    return std::nullopt;
  }

  // An ESC that does not follow its commands must not be stepped further.
  std::optional<std::string> check_response(const MotorRun& run, const StepPlan& plan, double from, double to) {
    const auto& st = run.steps.back();
    std::vector<double> before;
    std::vector<double> after;
    const HostTime prev = run.steps.size() > 1 ? run.steps[run.steps.size() - 2].command : motor_started_;
    for (const auto& p : run.telemetry) {
      if (p.t < st.command && p.t > prev + (st.command - prev) * 3 / 4) {
        before.push_back(p.rpm);
      } else if (p.t > st.command + (st.window_end - st.command) * 3 / 4) {
        after.push_back(p.rpm);
      }
    }
    if (before.empty() || after.empty()) {
      return std::nullopt;  // the telemetry watchdog speaks for missing data
    }
    const double b = before.back();
    const double a = after.back();
    if ((to > from && a - b < plan.min_response_rpm) || (to < from && b - a < plan.min_response_rpm)) {
      return fmt::format(
          "ESC not following commands: throttle {:.2f} -> {:.2f} moved the motor {:.0f} rpm (expected at least {:.0f})",
          from, to, a - b, plan.min_response_rpm);
    }
    return std::nullopt;
  }

  struct Current {
    MotorRun* run = nullptr;
    std::size_t motor = 0;
  };

  Runtime& rt_;
  const config::Airframe& airframe_;
  Hardware& hw_;
  can::dronecan::EscLink link_;
  std::vector<double> throttle_;
  Current current_;
  HostTime motor_started_{};
  std::optional<HostTime> last_telemetry_;
  double last_rpm_ = 0;
  std::optional<std::string> over_current_;
  std::optional<std::uint8_t> pending_tid_;
  std::optional<HostTime> step_on_wire_;
};

// The step observations of one motor from one rpm source.
std::vector<StepData> steps_from(const MotorRun& run, const std::vector<RpmPoint>* points,
                                 const std::vector<RpmInterval>* intervals) {
  std::vector<StepData> out;
  for (std::size_t i = 0; i < run.steps.size(); ++i) {
    const auto& st = run.steps[i];
    const Duration hold = st.window_end - st.command;
    const HostTime start = st.command - std::min(hold * 3 / 10, milliseconds(300));
    out.push_back(points != nullptr ? cut_step(*points, st.command, start, st.window_end, st.up)
                                    : cut_step(*intervals, st.command, start, st.window_end, st.up));
    if (i > 0) {
      out.back().since_previous = to_seconds(st.command - run.steps[i - 1].command);
    }
  }
  return out;
}

json estimate_json(const Estimate& e, double scale) {
  return {{"value", e.value * scale},
          {"uncertainty", e.sigma * scale},
          {"ci95_low", e.ci95_low() * scale},
          {"ci95_high", e.ci95_high() * scale}};
}

json fit_json(const FopdtFit& f, const std::string& source) {
  return {{"source", source},
          {"tau_up_ms", estimate_json(f.tau_up, 1e3)},
          {"tau_down_ms", estimate_json(f.tau_down, 1e3)},
          {"dead_time_ms", estimate_json(f.dead_time, 1e3)},
          {"residual_rms_rpm", f.residual_rms},
          {"samples", f.samples},
          {"steps", f.levels.size()},
          {"iterations", f.iterations},
          {"converged", f.converged}};
}

/// `v` to a whole number of 10^-digits. The step plots keep 1 us on their time axis (in ms) and a
/// ten-thousandth of the step, both far below the fit's uncertainty (tens of us) and the rpm noise
/// (a thousandth of a step and more), instead of 17 digits of float noise per sample: the plots
/// are most of a commissioning record, and of the calibration store. Division by the power of ten
/// gives the double nearest the decimal, which prints in that many digits.
double at_resolution(double v, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(v * scale) / scale;
}

// A plot of every step of one direction, normalized to its own levels, with the fitted model.
record::Plot step_plot(const std::string& id, const std::string& title, const std::vector<StepData>& steps,
                       const FopdtFit& f, bool up, bool intervals) {
  record::Series data{.label = intervals ? "tachometer (per revolution)" : "ESC telemetry", .style = "points"};
  double t_max = 0;
  for (std::size_t i = 0; i < steps.size() && i < f.levels.size(); ++i) {
    if (steps[i].up != up) {
      continue;
    }
    const auto& lv = f.levels[i];
    const double span = lv.y1 - lv.y0;
    if (std::abs(span) < 1e-9) {
      continue;
    }
    for (const auto& s : steps[i].samples) {
      data.point(at_resolution(0.5 * (s.t_a + s.t_b) * 1e3, 3), at_resolution((s.value - lv.y0) / span, 4));
      t_max = std::max(t_max, s.t_b);
    }
  }
  const double tau = up ? f.tau_up.value : f.tau_down.value;
  record::Series model{.label = "fitted model", .style = "line"};
  const StepLevels unit{0.0, 1.0};
  const double t_end = std::min(t_max, f.dead_time.value + 8 * tau);
  for (int i = 0; i <= 200; ++i) {
    const double t = -0.05 * t_end + 1.05 * t_end * i / 200.0;
    model.point(at_resolution(t * 1e3, 3), at_resolution(fopdt_point(unit, tau, f.dead_time.value, t), 4));
  }
  return record::Plot(id, title, record::Plot::Kind::line, "time since command on the wire (ms)",
                      "fraction of the step")
      .add(std::move(data))
      .add(std::move(model))
      .marker("dead time", f.dead_time.value * 1e3);
}

}  // namespace

record::Record run(Session& session, const config::Airframe& airframe, calibration::Store* store) {
  CommissionHardware hw = open_hardware(session, airframe);
  return run(session, airframe, hw, store);
}

calibration::ImportResult store_results(calibration::Store& store, record::Record& record) {
  record.results()["moved_since_last"] = moved_since_last(store, record.results()["calibration"]);
  return store.import_record(record.to_json());
}

record::Record run(Session& session, const config::Airframe& airframe, CommissionHardware& hw,
                   calibration::Store* store) {
  const StepPlan plan = load_step_plan(airframe);
  procedures::conditions::ConditionsScope conditions(session, "commission");
  record::Record rec(kProcedureName, kProcedureVersion, session.provenance());
  rec.provenance().backends["can"] = hw.bus->name();
  rec.subject() = {"airframe", airframe.model(), airframe.name()};
  const std::string started = session.runtime().wall_clock().utc_iso();
  auto clock_s = [&session] { return session.elapsed_s(); };

  json results = {{"airframe", airframe.name()},
                  {"model", airframe.model()},
                  {"airframe_file", airframe.file()},
                  {"rpm_source", hw.rpm_source},
                  {"plan",
                   {{"operating_points", plan.operating_points},
                    {"step", plan.step},
                    {"repeats", plan.repeats},
                    {"hold_ms", to_milliseconds(plan.hold)}}},
                  {"motors", json::array()},
                  {"calibration", json::array()}};
  if (!hw.tacho_capture.empty()) {
    results["tachometer_capture"] = hw.tacho_capture;
    rec.provenance().backends["tachometer"] = hw.tacho_capture;
  }
  if (hw.rig) {
    const auto& id = hw.rig->client().identity();
    rec.provenance().rig_serial = id.serial;
    rec.provenance().rig_firmware = id.firmware;
    rec.provenance().rig_link = hw.rig->link().provenance();
  }
  std::vector<record::Plot> plots;
  Controller ctl(session, airframe, hw);
  std::map<std::string, std::vector<Estimate>> esc_model_delays;  // telemetry latency per ESC model
  std::vector<std::string> delay_unknown;                         // motors timed command -> telemetry

  for (std::size_t k = 0; k < airframe.motors().size(); ++k) {
    const auto& motor = airframe.motors()[k];
    json mj = {{"position", motor.position},
               {"serial", motor.serial},
               {"esc_node_id", motor.esc_node_id},
               {"esc_index", motor.esc_index},
               {"status", "ok"}};
    if (session.runtime().stop_requested()) {
      mj["status"] = "skipped";
      mj["reason"] = "session stopped before this motor";
      results["motors"].push_back(mj);
      continue;
    }
    if (hw.rig && !hw.rig->link().is_open()) {
      mj["status"] = "skipped";
      mj["reason"] = "the rig (the tachometer's capture) was lost before this motor: " + hw.rig->link().lost_reason();
      results["motors"].push_back(mj);
      continue;
    }
    MotorRun run;
    const bool completed = rec.phase(fmt::format("motor {} ({})", motor.position, motor.serial), clock_s, [&] {
      run = ctl.run_motor(k, plan);
      if (hw.rig) {
        hw.rig->ensure_connected();  // the tachometer's edges stopped with it
      }
      if (run.abort_reason) {
        throw DeviceError(
            fmt::format("motor {} ({}): {}; zero throttle commanded", motor.position, motor.serial, *run.abort_reason),
            /*lost=*/true);
      }
    });
    mj["max_current_a"] = run.max_current_a;
    mj["telemetry_messages"] = run.telemetry.size();
    mj["tachometer_edges"] = run.edges.size();
    if (hw.tachos[k]) {
      mj["tachometer_lost_edges"] = hw.tachos[k]->lost_edges();
    }
    Duration tacho_sync_sigma{0};
    if (hw.rig) {
      tacho_sync_sigma = hw.rig->sync().estimate(session.runtime().now()).uncertainty;
      mj["tachometer_sync_uncertainty_us"] = to_microseconds(tacho_sync_sigma);
    }
    if (!completed) {
      mj["status"] = "aborted";
      mj["reason"] = run.abort_reason.value_or("device error");
      results["motors"].push_back(mj);
      continue;
    }
    try {
      const auto held = first_of_each_hold(run.telemetry);
      const auto tel_steps = steps_from(run, &held, nullptr);
      std::optional<FopdtFit> tel_fit;
      try {
        tel_fit = fit_fopdt(tel_steps);
        mj["telemetry_fit"] = fit_json(*tel_fit, "esc_telemetry");
      } catch (const BadInput& e) {
        if (!hw.tachos[k]) {
          throw;
        }
        mj["telemetry_fit"] = {{"source", "esc_telemetry"}, {"error", e.what()}};  // too coarse for this motor
      }
      FopdtFit primary;
      std::vector<StepData> primary_steps = tel_steps;
      bool from_tacho = false;
      if (hw.tachos[k]) {
        const auto revs = revolutions_from_edges(run.edges, hw.blades[k], milliseconds(200));
        primary_steps = steps_from(run, nullptr, &revs);
        primary = fit_fopdt(primary_steps);
        from_tacho = true;
        mj["tachometer_fit"] = fit_json(primary, "tachometer");
        // The rig's edges reach canonical time through its clock sync, the command through the
        // host's: the sync error shifts every edge alike, which the fit's scatter cannot show.
        primary.dead_time = motor_dead_time(primary.dead_time, {0.0, to_seconds(tacho_sync_sigma)});
        if (tel_fit) {
          // The telemetry's dead time is the motor's plus the ESC's sample-to-message delay.
          const Estimate latency{tel_fit->dead_time.value - primary.dead_time.value,
                                 std::hypot(tel_fit->dead_time.sigma, primary.dead_time.sigma)};
          mj["telemetry_latency_ms"] = estimate_json(latency, 1e3);
          if (!motor.esc_model.empty()) {
            esc_model_delays[motor.esc_model].push_back(latency);
          }
        }
        mj["dead_time_reference"] = "command_to_motor";
      } else {
        primary = *tel_fit;
        if (const auto known = known_telemetry_delay(motor, store)) {
          primary.dead_time = motor_dead_time(primary.dead_time, known->delay);
          mj["telemetry_delay"] = telemetry_delay_json(*known);
          mj["dead_time_reference"] = "command_to_motor";
        } else {
          // Telemetry alone cannot tell its own delay from the motor's dead time.
          mj["dead_time_reference"] = "command_to_telemetry";
          delay_unknown.push_back(motor.position);
        }
      }
      mj["rpm_source"] = from_tacho ? "tachometer" : "esc_telemetry";
      const std::map<std::string, const Estimate*> quantities = {
          {"tau_up_ms", &primary.tau_up}, {"tau_down_ms", &primary.tau_down}, {"dead_time_ms", &primary.dead_time}};
      for (const auto& [name, e] : quantities) {
        mj[name] = estimate_json(*e, 1e3);
        rec.measure({.name = fmt::format("{}.{}", motor.position, name),
                     .value = e->value * 1e3,
                     .unit = "ms",
                     .uncertainty = e->sigma * 1e3,
                     .description =
                         fmt::format("{} of motor {} ({})", name, motor.serial, mj["rpm_source"].get<std::string>())});
        results["calibration"].push_back(record::CalibrationValue{.kind = "actuator_unit",
                                                                  .key = motor.serial,
                                                                  .model = airframe.model(),
                                                                  .airframe = airframe.name(),
                                                                  .position = motor.position,
                                                                  .esc_node_id = motor.esc_node_id,
                                                                  .quantity = name,
                                                                  .value = e->value * 1e3,
                                                                  .unit = "ms",
                                                                  .uncertainty = e->sigma * 1e3,
                                                                  .ci95_low = e->ci95_low() * 1e3,
                                                                  .ci95_high = e->ci95_high() * 1e3}
                                             .to_json());
      }
      rec.measure({.name = fmt::format("{}.fit_residual_rpm", motor.position),
                   .value = primary.residual_rms,
                   .unit = "rpm",
                   .description = "RMS residual of the step fit"});
      mj["fit_residual_rpm"] = primary.residual_rms;
      plots.push_back(step_plot(fmt::format("commission-{}-up", motor.serial),
                                fmt::format("{} ({}) steps up", motor.position, motor.serial), primary_steps, primary,
                                true, from_tacho));
      plots.push_back(step_plot(fmt::format("commission-{}-down", motor.serial),
                                fmt::format("{} ({}) steps down", motor.position, motor.serial), primary_steps, primary,
                                false, from_tacho));
    } catch (const BadInput& e) {
      mj["status"] = "fit_failed";
      mj["reason"] = e.what();
      rec.mark_partial(fmt::format("motor {} ({}): {}", motor.position, motor.serial, e.what()));
    }
    results["motors"].push_back(mj);
  }
  ctl.hold_zero();
  for (const auto& [esc_model, delays] : esc_model_delays) {
    const Estimate d = combine_delays(delays);
    results["calibration"].push_back(record::CalibrationValue{.kind = "sensor_model",
                                                              .key = esc_model,
                                                              .quantity = kTelemetryDelayQuantity,
                                                              .value = d.value * 1e3,
                                                              .unit = "ms",
                                                              .uncertainty = d.sigma * 1e3,
                                                              .ci95_low = d.ci95_low() * 1e3,
                                                              .ci95_high = d.ci95_high() * 1e3}
                                         .to_json());
  }
  if (!delay_unknown.empty()) {
    rec.note(fmt::format(
        "dead time of motor(s) {} is command -> telemetry: it includes the ESC's telemetry delay, which telemetry "
        "alone cannot tell apart (declare telemetry_delay_ms in the airframe, or commission the ESC model once with "
        "the tachometer and give its esc_model)",
        fmt::join(delay_unknown, ", ")));
  }
  rec.results() = results;
  for (const auto& plot : plots) {
    rec.add_plot(plot);
  }
  rec.raw()["can"] = {{"commands_sent", ctl.link().commands_sent()},
                      {"status_transfers", ctl.link().counters().transfers},
                      {"crc_errors", ctl.link().counters().crc_errors},
                      {"toggle_errors", ctl.link().counters().toggle_errors},
                      {"bus_state", can::to_string(hw.bus->state())}};
  if (session.runtime().stop_requested()) {
    rec.set_aborted("stopped by the operator; zero throttle commanded");
  }
  conditions.finish(rec, session.runtime().now());
  session.finish(rec, started);
  return rec;
}

}  // namespace timerig::procedures::commission
