#include "procedures/pps/pps_procedure.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/sim/wiring.hpp"
#include "drivers/edges/mock/mock_gps.hpp"
#include "drivers/edges/mock/sim_edge_source.hpp"
#include "drivers/edges/rfc2783/rfc2783_source.hpp"
#include "drivers/gpio/gpiod_edge_source.hpp"
#include "procedures/pps/sync_truth_check.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/host/rig_edge_source.hpp"
#include "rig/sync/error_bound.hpp"
#include "rig/sync/make_estimator.hpp"

namespace timerig::pps {

namespace {

using nlohmann::json;

constexpr Duration kStep = milliseconds(500);

/// Everything acquired during the run, before any analysis.
struct Acquired {
  std::string host_name;
  std::vector<drivers::HostEdge> host_edges;
  drivers::EdgeLosses host_lost;
  std::string rig_name;
  std::vector<drivers::RigEdge> rig_edges;
  std::vector<drivers::QuantizationReport> reports;
  std::vector<EstimateAtEdge> estimates;
  std::optional<ClockModel<domain::Host, domain::Rig>> final_model;
  std::size_t exchanges = 0;
  std::size_t exchanges_rejected = 0;
  std::string rig_serial;
  std::string rig_firmware;
  json rig_link = json::object();
  drivers::EdgeLosses rig_lost;  ///< edges the rig's capture lost (log overflow, link)
  bool has_rig = false;
  bool reports_quantization = false;
};

template <class Edge>
std::vector<Edge> rising(const std::vector<Edge>& edges) {
  std::vector<Edge> out;
  std::copy_if(edges.begin(), edges.end(), std::back_inserter(out),
               [](const Edge& e) { return e.polarity == drivers::Polarity::rising; });
  return out;
}

/// The PPS as the host sees it: the bench's `pps:` source, open and (on real devices) pumped by
/// the runtime. On a simulated bench, the mock GPS drives the wire and a mock host input stamps it.
struct HostObserver {
  std::shared_ptr<drivers::HostEdgeSource> source;
  std::unique_ptr<drivers::MockGps> gps;  ///< simulated benches only
  std::string name;
  /// The real source's poll, pumped by the runtime while this observer lives.
  RealRuntime::PumpRegistration pump;
};

/// Registers a real source's poll as a pump of the runtime.
template <class Source>
RealRuntime::PumpRegistration pump_with(Session& session, const std::shared_ptr<Source>& source, const char* driver) {
  auto* real = dynamic_cast<RealRuntime*>(&session.runtime());
  if (real == nullptr) {
    throw BadInput(fmt::format("pps: driver {} needs a bench with real devices (the session is simulated)", driver));
  }
  return real->add_pump([raw = source.get()](Duration max_wait) { raw->poll(std::min(max_wait, milliseconds(200))); });
}

HostObserver open_host_observer(Session& session) {
  const auto& section = session.bench().device("pps");
  const auto& node = section.node;
  HostObserver h;
  if (section.driver == "mock") {
    if (session.world() == nullptr) {
      node.fail("driver", "rfc2783 or gpiod (the mock GPS needs a simulated bench)");
    }
    auto& world = *session.world();
    const auto params = drivers::MockGpsParams::parse(node);
    h.gps = std::make_unique<drivers::MockGps>(world, params);
    h.source = std::make_shared<drivers::SimEdgeSource>(
        world, sim::kGpsPpsLine, "host-pps (mock)",
        drivers::SimStamping{.latency = Duration{std::llround(params.host_latency_ns)},
                             .jitter = Duration{std::llround(params.host_jitter_ns)}});
    h.name = h.source->name();
  } else if (section.driver == "rfc2783") {
    node.expect_keys(
        {"driver", "device", "edges", "assert_is_rising", "rig_channel", "host_latency_us", "host_latency_sigma_us"});
    drivers::Rfc2783Options o;
    const auto edges = node.choice_or("edges", {"assert", "clear", "both"}, "assert");
    o.capture_assert = edges != "clear";
    o.capture_clear = edges != "assert";
    o.assert_is_rising = node.boolean_or("assert_is_rising", true);
    const auto path = node.string("device");
    auto source =
        std::make_shared<drivers::Rfc2783Source>(path, std::make_unique<drivers::TimeppsApi>(path), o,
                                                 std::make_unique<SystemRealtimeClock>(session.runtime().clock()));
    h.pump = pump_with(session, source, "rfc2783");
    h.source = source;
    h.name = path;
  } else {
    node.expect_keys({"driver", "chip", "line", "debounce_us", "kernel_stamps", "rig_channel", "host_latency_us",
                      "host_latency_sigma_us"});
    drivers::GpiodEdgeOptions o;
    o.chip = node.string("chip");
    o.offset = static_cast<unsigned>(node.integer("line", config::Range::between(0, 4095)));
    o.edges = drivers::EdgeRequest::rising;
    o.debounce = from_microseconds(node.number_or("debounce_us", 0.0, config::Range::non_negative()));
    o.expected_period = seconds(1);
    // Kernels before 5.7 stamp GPIO events on CLOCK_REALTIME.
    if (node.choice_or("kernel_stamps", {"monotonic", "realtime"}, "monotonic") == "realtime") {
      o.realtime_minus_monotonic = drivers::measure_realtime_minus_monotonic();
    }
    auto source = std::make_shared<drivers::GpiodEdgeSource>(o);
    h.pump = pump_with(session, source, "gpiod");
    h.source = source;
    h.name = source->name();
  }
  return h;
}

/// Acquires the PPS for the run's duration from the host's observer and, when the PPS wire also
/// goes to a rig input (`pps.rig_channel`) and the bench has a rig, from the rig's input capture
/// through the rig's own host driver (sim, hid, usb, serial, qemu alike): the rig's timer stamps
/// the pulses, and its clock sync runs the chosen estimator over the rig's link, so that link's
/// asymmetry is what the truth check finds.
void acquire(Session& session, const PpsOptions& options, Acquired& a) {
  auto& runtime = session.runtime();
  const auto& bench = session.bench();
  HostObserver host = open_host_observer(session);
  const auto rig_channel = bench.device("pps").node.integer_or("rig_channel", -1, config::Range::between(-1, 63));
  a.host_name = host.name;
  a.reports_quantization = host.gps && host.gps->reports_quantization();

  std::unique_ptr<rig::host::RigDevice> rig;
  std::unique_ptr<rig::host::RigCapturedEdgeSource> capture;
  rig::SyncErrorBound error_bound;
  if (rig_channel >= 0 && bench.has("rig")) {
    rig = rig::host::open_rig(bench, runtime, rig::make_clock_sync_estimator(options.estimator));
    error_bound.set_timer_hz(rig->client().identity().timer_hz);
    rig->sync().observe([&error_bound](const rig::SyncExchange& x, bool /*used*/) { error_bound.add(x); });
    rig->client().on_reset([&error_bound](const rig::host::RigIdentity&) { error_bound.clear(); });
    rig->sync().start(rig::kDefaultSyncSchedule);
    capture = std::make_unique<rig::host::RigCapturedEdgeSource>(*rig, static_cast<std::uint8_t>(rig_channel));
    a.rig_name = capture->name();
    a.rig_serial = rig->client().identity().serial;
    a.rig_firmware = rig->client().identity().firmware;
    a.rig_link = rig->link().provenance();
    a.has_rig = true;
  }

  const HostTime end = runtime.now() + options.duration;
  // The counts and the final model are kept however the acquisition ends: a device lost mid-run
  // leaves its edges so far for the analysis, and the record says it is partial.
  const auto finish = [&] {
    a.host_lost = host.source->losses();
    if (rig) {
      rig->sync().stop();
      a.exchanges = rig->sync().accepted() + rig->sync().rejected();
      a.exchanges_rejected = rig->sync().rejected();
      a.rig_lost = capture->losses();
      if (const auto est = rig->sync().estimate(runtime.now()); est.converged) {
        a.final_model = est.model;
      }
    }
  };
  try {
    while (runtime.now() < end && !runtime.stop_requested()) {
      if (host.gps) {
        host.gps->run_until(sim::to_sim(runtime.now() + seconds(2)));
      }
      runtime.wait_until(std::min(end, runtime.now() + kStep));
      if (rig) {
        for (auto& e : capture->take_edges()) {
          a.rig_edges.push_back(e);
        }
      }
      if (host.gps) {
        for (auto& r : host.gps->take_quantization_reports()) {
          a.reports.push_back(r);
        }
      }
      for (auto& e : host.source->take_edges()) {
        if (rig && e.polarity == drivers::Polarity::rising) {
          const auto est = rig->sync().estimate(e.canonical);
          if (est.converged) {
            a.estimates.push_back({e.canonical, est.model, est.uncertainty, error_bound.at(est, e.canonical)});
          }
        }
        a.host_edges.push_back(e);
      }
      if (rig) {
        rig->ensure_connected();  // after taking what arrived before it went
      }
    }
  } catch (const DeviceError&) {
    finish();
    throw;
  }
  finish();
}

json histogram_plot(const std::string& id, const std::string& title, const stats::LatencyHistogram& h) {
  json x = json::array();
  json y = json::array();
  for (const auto& b : h.buckets_json()) {
    x.push_back(b[0].get<double>());
    y.push_back(b[2].get<double>());
  }
  return {{"id", id},
          {"title", title},
          {"kind", "histogram"},
          {"x_label", "|residual| (ns)"},
          {"y_label", "pulses"},
          {"series", json::array({{{"label", "pulses"}, {"x", x}, {"y", y}, {"style", "bars"}}})}};
}

struct SourceAnalysis {
  std::string name;
  std::string clock;
  PulseTrainResult raw;
  std::optional<PulseTrainResult> corrected;
  drivers::EdgeLosses lost;
  std::uint64_t pulses_lost = 0;  ///< gaps in the train that the observer lost (not the source's misses)
  [[nodiscard]] const PulseTrainResult& best() const { return corrected ? *corrected : raw; }
};

/// Of the pulses the guard counts as missed, takes out those the observer itself lost: between two
/// accepted pulses, edges whose sequence numbers never arrived (a rig's edge report lost on its
/// link). Those pulses were sent; counting them as the source's missed pulses would blame the GPS.
/// `stamps` are what the train was analysed from, `sequences` the observer's numbers of the same
/// edges. Returns how many were taken out.
std::uint64_t take_out_observer_losses(PulseTrainResult& r, const std::vector<std::int64_t>& stamps,
                                       const std::vector<std::uint64_t>& sequences) {
  std::map<std::int64_t, std::size_t> position;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    position.emplace(stamps[i], i);
  }
  std::uint64_t lost = 0;
  for (std::size_t k = 1; k < r.pulses.size(); ++k) {
    const auto& a = r.pulses[k - 1];
    const auto& b = r.pulses[k];
    const auto missed = static_cast<std::uint64_t>(b.index - a.index - 1);
    if (missed == 0) {
      continue;
    }
    const std::size_t pa = position.at(a.stamp_ns);
    const std::size_t pb = position.at(b.stamp_ns);
    const std::uint64_t numbered = sequences[pb] > sequences[pa] ? sequences[pb] - sequences[pa] - 1 : 0;
    const std::uint64_t received = pb > pa ? pb - pa - 1 : 0;
    lost += std::min(missed, numbered > received ? numbered - received : 0);
  }
  r.missed -= std::min(r.missed, lost);
  return lost;
}

json source_json(const SourceAnalysis& s) {
  const auto& r = s.best();
  json adev = json::array();
  for (const auto& p : r.adev) {
    adev.push_back({{"tau_s", p.tau_s}, {"adev", p.adev}, {"terms", p.terms}});
  }
  json j = {{"name", s.name},
            {"clock", s.clock},
            {"pulses", r.pulses.size()},
            {"missed_pulses", r.missed},
            {"spurious_pulses", r.spurious},
            {"lost_edges", s.lost.count ? json(*s.lost.count) : json(nullptr)},
            {"pulses_lost_by_observer", s.pulses_lost},
            {"period_ns", r.period_ns},
            {"period_sigma_ns", r.period_sigma_ns},
            {"frequency_offset_ppm", r.frequency_offset_ppm},
            {"jitter_ns", r.abs_jitter.summary_json(1.0)},
            {"jitter_rms_ns", r.jitter_rms_ns},
            {"quantization_corrected", s.corrected.has_value()},
            {"adev", adev}};
  if (!s.lost.count) {
    j["lost_edges_unknown"] = s.lost.unknown_because;
  }
  if (s.corrected) {
    j["jitter_uncorrected_ns"] = s.raw.abs_jitter.summary_json(1.0);
    j["jitter_rms_uncorrected_ns"] = s.raw.jitter_rms_ns;
  }
  return j;
}

/// The sync estimate's error bound once PPS truth has measured the link asymmetry. Ping-pong's
/// bound allows the whole round trip's split to be unknown; with the asymmetry measured as
/// a +- sigma, an estimate corrected by a/2 is off by at most that bound less |a|/2 (the split's
/// known part), plus three sigmas of a/2. Uncorrected, the bound stays the ping-pong one. Checked
/// against the truth at every edge.
struct SyncErrorBoundWithPps {
  std::optional<double> final_us;
  std::size_t violations = 0;
};

SyncErrorBoundWithPps pps_error_bound(const TruthCheckResult& t, bool applied) {
  SyncErrorBoundWithPps out;
  const double known_ns = applied ? std::abs(t.asymmetry_ns) / 2.0 - 3.0 * t.asymmetry_sigma_ns / 2.0 : 0.0;
  for (std::size_t i = 0; i < t.pairs.size(); ++i) {
    if (!t.pairs[i].error_bound_ns) {
      continue;
    }
    const double bound_ns = *t.pairs[i].error_bound_ns - std::max(0.0, known_ns);
    const double error_ns = applied ? t.corrected_residuals_ns[i] : t.pairs[i].residual_ns();
    out.violations += std::abs(error_ns) > bound_ns ? 1 : 0;
    out.final_us = bound_ns * 1e-3;
  }
  return out;
}

/// The host observer's stamping latency as the bench declares it: `pps.host_latency_us` (default 0)
/// and its one sigma `pps.host_latency_sigma_us` (default half the latency).
HostStampLatency declared_host_latency(const config::ConfigNode& pps) {
  const double latency_us = pps.number_or("host_latency_us", 0.0, config::Range::non_negative());
  const double sigma_us = pps.number_or("host_latency_sigma_us", latency_us / 2.0, config::Range::non_negative());
  return {from_microseconds(latency_us), from_microseconds(sigma_us)};
}

/// The quantization error reported for the pulse that arrived at host time `h`, if any: the
/// latest report received within the second before the edge.
std::optional<Duration> qerr_for(const std::vector<drivers::QuantizationReport>& reports, HostTime h) {
  std::optional<Duration> found;
  for (const auto& r : reports) {
    if (r.received <= h && h - r.received < seconds(1)) {
      found = r.error;
    }
  }
  return found;
}

}  // namespace

/// Each observer's pulse train (quantization-corrected where the receiver reports its error) and,
/// with a rig, the sync truth check. Throws BadInput when there are too few pulses to analyse.
std::vector<SourceAnalysis> analyse_sources(const Acquired& a, const PpsOptions& options,
                                            const HostStampLatency& host_latency,
                                            std::optional<TruthCheckResult>& truth) {
  std::vector<SourceAnalysis> sources;
  const auto host_rising = rising(a.host_edges);
  const auto rig_rising = rising(a.rig_edges);
  if (a.has_rig) {
    truth = run_truth_check(a.estimates, rig_rising, host_latency);
  }
  // Host observer: each edge's reported quantization error found by arrival order.
  {
    SourceAnalysis s{a.host_name, "host", {}, std::nullopt, a.host_lost, 0};
    std::vector<std::int64_t> stamps;
    std::vector<std::int64_t> corrected;
    bool all_reported = a.reports_quantization;
    for (const auto& e : host_rising) {
      stamps.push_back(e.canonical.ns());
      const auto q = qerr_for(a.reports, e.canonical);
      corrected.push_back(e.canonical.ns() - (q ? q->count() : 0));
    }
    s.raw = analyse_pulse_train(stamps, options.guard, options.adev_taus_s);
    if (all_reported) {
      s.corrected = analyse_pulse_train(corrected, options.guard, options.adev_taus_s);
    }
    sources.push_back(std::move(s));
  }
  if (a.has_rig) {
    SourceAnalysis s{a.rig_name, "rig", {}, std::nullopt, a.rig_lost, 0};
    std::vector<std::int64_t> stamps;
    std::vector<std::uint64_t> sequences;
    for (const auto& e : rig_rising) {
      stamps.push_back(e.source.ns());
      sequences.push_back(e.sequence);
    }
    s.raw = analyse_pulse_train(stamps, options.guard, options.adev_taus_s);
    s.pulses_lost = take_out_observer_losses(s.raw, stamps, sequences);
    if (a.reports_quantization && a.final_model) {
      // A rig edge finds its report through the host time the converged estimate maps it to;
      // the estimate is good to far better than the half second between report and pulse.
      std::vector<std::int64_t> corrected;
      for (const auto& e : rig_rising) {
        const auto q = qerr_for(a.reports, a.final_model->invert(e.source));
        corrected.push_back(e.source.ns() - (q ? q->count() : 0));
      }
      s.corrected = analyse_pulse_train(corrected, options.guard, options.adev_taus_s);
      take_out_observer_losses(*s.corrected, corrected, sequences);
    }
    sources.push_back(std::move(s));
  }
  return sources;
}

record::Record run_pps(Session& session, const PpsOptions& options) {
  record::Record rec("pps", "1.0", session.provenance());
  const auto& pps_section = session.bench().device("pps");
  const bool simulated = pps_section.driver == "mock";
  if (!simulated && pps_section.driver != "rfc2783" && pps_section.driver != "gpiod") {
    pps_section.node.fail("driver", "mock, rfc2783 or gpiod");
  }
  rec.subject() = {"pps_source", simulated ? "mock-gps" : "rfc2783", pps_section.node.string_or("device", "gps.pps")};
  const std::string started = session.runtime().wall_clock().utc_iso();
  auto clock_s = [&session] { return session.elapsed_s(); };

  const HostStampLatency host_latency = declared_host_latency(pps_section.node);
  Acquired a;
  if (!rec.phase("acquire", clock_s, [&] { acquire(session, options, a); }) && !rec.partial()) {
    rec.set_times(started, session.runtime().wall_clock().utc_iso());
    return rec;
  }
  rec.provenance().rig_serial = a.rig_serial;
  rec.provenance().rig_firmware = a.rig_firmware;
  rec.provenance().rig_link = a.rig_link;

  std::vector<SourceAnalysis> sources;
  std::optional<TruthCheckResult> truth;
  rec.phase("analyse", clock_s, [&] {
    try {
      sources = analyse_sources(a, options, host_latency, truth);
    } catch (const BadInput& e) {
      if (!rec.partial()) {
        throw;
      }
      // The device went before there was enough to analyse: the partial record says what came.
      rec.note(std::string("nothing analysed: ") + e.what());
      truth.reset();
    }
  });
  if (sources.empty()) {
    rec.set_times(started, session.runtime().wall_clock().utc_iso());
    return rec;
  }

  json& results = rec.results();
  json plots = json::array();
  results["duration_s"] = to_seconds(options.duration);
  results["sources"] = json::array();
  std::uint64_t missed = 0;
  std::uint64_t spurious = 0;
  for (const auto& s : sources) {
    const auto& r = s.best();
    results["sources"].push_back(source_json(s));
    missed = std::max(missed, r.missed);
    spurious = std::max(spurious, r.spurious);
    const std::string prefix = s.clock + ".";
    rec.measure({.name = prefix + "period_ns",
                 .value = r.period_ns,
                 .unit = "ns",
                 .uncertainty = r.period_sigma_ns,
                 .description = "PPS period in the " + s.clock + " clock (" + s.name + ")"});
    rec.measure({.name = prefix + "jitter_p99_ns",
                 .value = r.abs_jitter.quantile_ns(0.99),
                 .unit = "ns",
                 .description = "p99 of |residual| about the fitted pulse grid"});
    rec.measure({.name = prefix + "missed_pulses", .value = static_cast<double>(r.missed), .unit = "pulses"});
    rec.measure({.name = prefix + "spurious_pulses", .value = static_cast<double>(r.spurious), .unit = "pulses"});
    plots.push_back(histogram_plot("jitter_" + s.clock, "PPS jitter seen by " + s.name, r.abs_jitter));
    json ax = json::array();
    json ay = json::array();
    for (const auto& p : r.adev) {
      ax.push_back(p.tau_s);
      ay.push_back(p.adev);
    }
    plots.push_back({{"id", "adev_" + s.clock},
                     {"title", "Allan deviation of the " + s.clock + " clock against GPS"},
                     {"kind", "line"},
                     {"x_label", "tau (s)"},
                     {"y_label", "ADEV"},
                     {"series", json::array({{{"label", s.name}, {"x", ax}, {"y", ay}, {"style", "line"}}})}});
  }
  results["missed_pulses"] = missed;
  results["spurious_pulses"] = spurious;
  results["calibration"] = json::array();

  const auto rig_it = std::find_if(sources.begin(), sources.end(), [](const auto& s) { return s.clock == "rig"; });
  if (rig_it != sources.end()) {
    const auto& r = rig_it->best();
    const double ppm_sigma = r.period_sigma_ns / r.period_ns * 1e6;
    results["oscillator_ppm"] = record::with_uncertainty(r.frequency_offset_ppm, ppm_sigma, "uncertainty_ppm");
    rec.measure({.name = "rig.oscillator_ppm",
                 .value = r.frequency_offset_ppm,
                 .unit = "ppm",
                 .uncertainty = ppm_sigma,
                 .description = "rig oscillator frequency offset against GPS"});
    results["calibration"].push_back({{"kind", "rig_unit"},
                                      {"key", a.rig_serial},
                                      {"quantity", "oscillator_ppm"},
                                      {"value", r.frequency_offset_ppm},
                                      {"unit", "ppm"},
                                      {"uncertainty", ppm_sigma}});
  } else {
    rec.note("no rig input is wired to the PPS (pps.rig_channel): no oscillator or sync truth check");
  }

  if (truth && !truth->pairs.empty()) {
    const auto& t = *truth;
    results["asymmetry_us"] = record::with_uncertainty(t.asymmetry_ns * 1e-3, t.asymmetry_sigma_ns * 1e-3);
    std::vector<double> abs_res;
    std::vector<double> abs_corr;
    json rx = json::array();
    json ry = json::array();
    json cy = json::array();
    const auto t0 = t.pairs.front().host;
    for (std::size_t i = 0; i < t.pairs.size(); ++i) {
      abs_res.push_back(std::abs(t.pairs[i].residual_ns()));
      abs_corr.push_back(std::abs(t.corrected_residuals_ns[i]));
      rx.push_back(to_seconds(t.pairs[i].host - t0));
      ry.push_back(t.pairs[i].residual_ns() * 1e-3);
      cy.push_back(t.corrected_residuals_ns[i] * 1e-3);
    }
    const SyncErrorBoundWithPps bound = pps_error_bound(t, options.apply_asymmetry);
    json sync = {{"estimator", options.estimator},
                 {"pairs", t.pairs.size()},
                 {"unpaired_host_edges", t.unpaired_host},
                 {"exchanges", a.exchanges},
                 {"exchanges_rejected", a.exchanges_rejected},
                 {"host_latency_us", to_microseconds(t.host_latency.latency)},
                 {"host_latency_sigma_us", to_microseconds(t.host_latency.sigma)},
                 {"residual_mean_us", t.residual_mean_ns * 1e-3},
                 {"residual_mean_sigma_us", t.residual_mean_sigma_ns * 1e-3},
                 {"residual_sd_us", t.residual_sd_ns * 1e-3},
                 {"residual_correlation_edges", t.residual_correlation_edges},
                 {"effective_samples", t.effective_samples},
                 {"residual_p99_us", stats::sample_quantile(abs_res, 0.99) * 1e-3},
                 {"error_bound_us", bound.final_us ? json(*bound.final_us) : json(nullptr)},
                 {"error_bound_violations", bound.violations},
                 {"asymmetry_applied", options.apply_asymmetry}};
    if (options.apply_asymmetry) {
      sync["applied_asymmetry_us"] = t.asymmetry_ns * 1e-3;
      sync["corrected_residual_p99_us"] = stats::sample_quantile(abs_corr, 0.99) * 1e-3;
    }
    results["sync_truth"] = sync;
    rec.measure({.name = "asymmetry_us",
                 .value = t.asymmetry_ns * 1e-3,
                 .unit = "us",
                 .uncertainty = t.asymmetry_sigma_ns * 1e-3,
                 .description = "link asymmetry (extra host->rig delay) revealed by PPS truth"});
    rec.measure({.name = "sync_residual_p99_us",
                 .value = stats::sample_quantile(options.apply_asymmetry ? abs_corr : abs_res, 0.99) * 1e-3,
                 .unit = "us",
                 .description =
                     options.apply_asymmetry ? "estimator - PPS truth, asymmetry corrected" : "estimator - PPS truth"});
    json series = json::array({{{"label", "estimator - truth"}, {"x", rx}, {"y", ry}, {"style", "points"}}});
    if (options.apply_asymmetry) {
      series.push_back({{"label", "asymmetry corrected"}, {"x", rx}, {"y", cy}, {"style", "points"}});
    }
    plots.push_back({{"id", "sync_residual"},
                     {"title", "Ping-pong offset minus PPS truth"},
                     {"kind", "scatter"},
                     {"x_label", "time (s)"},
                     {"y_label", "residual (us)"},
                     {"series", series}});
  } else if (a.has_rig) {
    rec.mark_partial("sync truth check: the estimator never converged or no edges could be paired");
  }
  rec.raw()["plots"] = plots;
  rec.set_times(started, session.runtime().wall_clock().utc_iso());
  return rec;
}

}  // namespace timerig::pps
