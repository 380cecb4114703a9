#pragma once
// Everything a procedure needs from its surroundings, built once from the CLI's options: the bench,
// the runtime (the simulated world for a mocked bench, the host's clock otherwise), the seed, the
// output folder and the provenance every record starts from.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/config/bench.hpp"
#include "core/record/record.hpp"
#include "core/runtime/runtime.hpp"

namespace timerig {

struct SessionOptions {
  std::string bench_path;
  std::string out_dir = "out";
  std::optional<std::uint64_t> seed;
  std::string conditions = "cold";
  bool verbose = false;
  bool quiet = false;
};

class Session {
 public:
  explicit Session(SessionOptions options);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  [[nodiscard]] const config::Bench& bench() const { return bench_; }
  [[nodiscard]] Runtime& runtime() { return *runtime_; }
  /// The simulated world, or nullptr on a bench with real devices.
  [[nodiscard]] sim::SimWorld* world() { return world_.get(); }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }
  [[nodiscard]] const SessionOptions& options() const { return options_; }
  [[nodiscard]] const std::string& out_dir() const { return options_.out_dir; }
  /// Draw progress bars (stderr is a terminal and not --quiet).
  [[nodiscard]] bool interactive() const;
  [[nodiscard]] bool quiet() const { return options_.quiet; }
  /// Provenance for a new record: bench, backends, conditions, seed, software version.
  [[nodiscard]] record::Provenance provenance() const;
  /// Seconds since the session's start on its canonical clock, for phase timing.
  [[nodiscard]] double elapsed_s() const;

 private:
  SessionOptions options_;
  config::Bench bench_;
  std::uint64_t seed_;
  std::unique_ptr<sim::SimWorld> world_;
  std::unique_ptr<Runtime> runtime_;
  HostTime started_;
};

/// The conditions a procedure may run under.
bool is_valid_condition(const std::string& c);

}  // namespace timerig
