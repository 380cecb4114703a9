#include "procedures/conditions/conditions.hpp"

#include <fmt/format.h>

#include "core/sim/sim_world.hpp"

namespace timerig::conditions {

ConditionsScope::ConditionsScope(Session& session) : session_(session) {
  const auto& c = session.options().conditions;
  if (c == "loaded") {
    loaded_ = true;
    load_ = parse_load(session.bench());
    if (session.world() == nullptr) {
      generators_ = std::make_unique<LoadGenerators>(load_);
    }
  } else if (c == "endurance") {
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

void ConditionsScope::finish(record::Record& rec, HostTime end) {
  if (loaded_) {
    if (generators_) {
      rec.note(fmt::format("loaded: {} ({} cpu iterations, {} MB rewritten, {} MB written)", load_.describe(),
                           generators_->cpu_iterations(), generators_->memory_bytes_touched() >> 20U,
                           generators_->io_bytes_written() >> 20U));
      generators_.reset();
    } else {
      rec.note(
          fmt::format("loaded: {}", load_.mock ? load_.describe() : "the bench's load: section names no mock traffic"));
    }
    rec.results()["load"] = load_.describe();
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

}  // namespace timerig::conditions
