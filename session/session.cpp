#include "session/session.hpp"

#include "core/errors.hpp"
#include "core/progress/progress.hpp"
#include "timerig_version.hpp"

namespace timerig {

bool is_valid_condition(const std::string& c) {
  return c == "cold" || c == "loaded" || c == "endurance" || c == "live";
}

Session::Session(SessionOptions options)
    : options_(std::move(options)),
      bench_(config::Bench::load(options_.bench_path)),
      seed_(options_.seed.value_or(bench_.seed().value_or(1))) {
  if (!is_valid_condition(options_.conditions)) {
    throw BadInput("--conditions: got \"" + options_.conditions + "\", expected cold, loaded, endurance or live");
  }
  if (bench_.fully_simulated()) {
    world_ = std::make_unique<sim::SimWorld>(seed_);
    runtime_ = std::make_unique<SimRuntime>(*world_);
  } else {
    runtime_ = std::make_unique<RealRuntime>();
  }
  started_ = runtime_->now();
}

bool Session::interactive() const { return !options_.quiet && Progress::stderr_is_terminal(); }

double Session::elapsed_s() const { return to_seconds(runtime_->now() - started_); }

record::Provenance Session::provenance() const {
  record::Provenance p;
  p.bench_name = bench_.name();
  p.bench_file = bench_.file();
  p.conditions = options_.conditions;
  p.software_version = kSoftwareVersion;
  p.seed = seed_;
  p.simulated = world_ != nullptr;
  for (const auto& [kind, device] : bench_.devices()) {
    p.backends[kind] = device.driver;
  }
  return p;
}

}  // namespace timerig
