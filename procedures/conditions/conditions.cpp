#include "procedures/conditions/conditions.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/sim/sim_world.hpp"

namespace timerig::procedures::conditions {

namespace {
// The procedures whose simulated pipeline takes mock traffic, and that feed endurance windows.
constexpr const char* kSimulatedLoadRuns = "pipeline-latency";
constexpr const char* kEnduranceRuns = "pipeline-latency";
}  // namespace

ConditionsScope::ConditionsScope(Session& session, const std::string& procedure, Honours honours) : session_(session) {
  const auto& c = session.options().conditions;
  const bool simulated = session.world() != nullptr;
  if (c == "loaded") {
    load_ = parse_load(session.bench());
    if (simulated && !honours.simulated_load) {
      throw BadInput(fmt::format(
          "--conditions loaded: {} cannot be loaded on a simulated bench (its simulated devices do not feel "
          "the host's load); what can: {} on a simulated bench, any procedure on a bench with real devices "
          "and a load: section",
          procedure, kSimulatedLoadRuns));
    }
    if (simulated && !load_.mock) {
      throw BadInput(session.bench().file() +
                     ": --conditions loaded needs the bench's load: section to name mock traffic (load.mock) on a "
                     "simulated bench");
    }
    if (!simulated && !load_.has_real_load()) {
      throw BadInput(session.bench().file() +
                     ": --conditions loaded needs the bench's load: section to name real stressors (cpu_threads, "
                     "memory_mb, io_mb_s) on a bench with real devices");
    }
    loaded_ = true;
    if (!simulated) {
      generators_ = std::make_unique<LoadGenerators>(load_);
    }
  } else if (c == "endurance") {
    if (!honours.endurance) {
      throw BadInput(
          fmt::format("--conditions endurance: {} has no per-message latency to split into windows; what can: {}",
                      procedure, kEnduranceRuns));
    }
    std::optional<config::ConfigNode> settings;
    if (const auto procs = session.bench().root().optional_child("procedures")) {
      settings = procs->optional_child("endurance");
    }
    // The process's resident memory on every bench (a leak is the process's, simulated or not);
    // on a simulated one also the world's pending events, which grow with work that never ends.
    EnduranceWindows::Probe objects;
    if (sim::SimWorld* world = session.world()) {
      objects = [world] { return std::optional<std::size_t>(world->scheduler().pending()); };
    }
    windows_ = std::make_unique<EnduranceWindows>(EnduranceConfig::parse(settings), session.runtime().now(),
                                                  process_rss_kb, objects);
  }
}

std::optional<MockTraffic> ConditionsScope::mock_traffic() const {
  return loaded_ && session_.world() != nullptr ? load_.mock : std::nullopt;
}

void ConditionsScope::observe(HostTime at, Duration latency) {
  if (windows_) {
    windows_->add(at, latency);
  }
}

void ConditionsScope::finish(record::Record& rec, HostTime end, const nlohmann::json& mock_achieved) {
  if (loaded_) {
    nlohmann::json evidence = {{"settings", load_.to_json()}};
    if (generators_) {
      evidence["achieved"] = generators_->achieved_json();
      rec.note(fmt::format("loaded: {} ({} cpu iterations, {} MB rewritten, {} MB written)", load_.describe(),
                           generators_->cpu_iterations(), generators_->memory_bytes_touched() >> 20U,
                           generators_->io_bytes_written() >> 20U));
      generators_.reset();
    } else {
      evidence["achieved"] = mock_achieved;
      rec.note(fmt::format("loaded: {}", load_.describe()));
    }
    rec.results()["load"] = evidence;
  }
  if (windows_) {
    const auto verdict = windows_->finish(end);
    windows_->apply_to(rec, verdict);
    rec.note(fmt::format(
        "endurance: {} windows, windowed p99 {} (Mann-Kendall p = {:.3g}), memory growth {:.2f}x, memory {}",
        windows_->windows().size(), verdict.creeping ? "CREEPS" : "stable", verdict.trend.p_value,
        verdict.memory_growth, verdict.memory_flat ? "flat" : "GROWS"));
  }
}

}  // namespace timerig::procedures::conditions
