#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/config/config_error.hpp"
#include "core/sim/rng.hpp"
#include "core/stats/latency_histogram.hpp"
#include "reports/budget.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/schema.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::reports;

namespace {
BudgetSpec budget_from(const std::string& yaml) {
  return parse_budget(config::ConfigNode::from_string(yaml, "budget.yaml"));
}

/// Monte Carlo p-quantile of the sum of the stages, in ms: the ground truth the grid never sees.
double sampled_sum_quantile(const BudgetSpec& spec, double p, int n, std::uint64_t seed) {
  auto rng = sim::Rng::stream(seed, "budget-mc");
  stats::LatencyHistogram h;
  for (int i = 0; i < n; ++i) {
    Duration total{0};
    for (const auto& s : spec.stages) {
      total += s.distribution->sample(rng);
    }
    h.add(total);
  }
  return h.quantile_ns(p) * 1e-6;
}
}  // namespace

TEST_CASE("the UAV obstacle-avoidance budget composes and its p99 is below the sum of the stage p99s") {
  const auto spec = load_budget(test::source_path("fixtures/budgets/uav-obstacle-avoidance.yaml"));
  REQUIRE(spec.stages.size() == 7);
  const auto r = compose(spec);
  CHECK(r.p50_ms < r.p99_ms);
  CHECK(r.p99_ms < r.p999_ms);
  CHECK(r.p99_ms < r.sum_of_p99_ms);
  // The stages rarely peak together: adding percentiles overstates this budget by over 100 ms.
  CHECK(r.sum_of_p99_ms - r.p99_ms > 100.0);
  CHECK(r.dominant_stage == "camera_detection");
  CHECK(r.standoff_m == Approx(15.0 * r.p99_ms / 1000.0));
  CHECK(r.closes == (r.p99_ms <= 550.0));
  // The stages' ranges add up to a loop of about 160-650 ms.
  CHECK(r.p50_ms > 160.0);
  CHECK(r.p999_ms < 650.0);
  // The convolution agrees with a Monte Carlo sum of the same stages.
  CHECK(r.p99_ms == Approx(sampled_sum_quantile(spec, 0.99, 200000, 7)).epsilon(0.01));
  CHECK(r.p50_ms == Approx(sampled_sum_quantile(spec, 0.5, 200000, 8)).epsilon(0.005));
}

TEST_CASE("convolution reproduces analytic sums") {
  SECTION("two uniforms make a triangle") {
    const auto spec = budget_from(R"(
budget: tri
speed_m_s: 1
freshness_budget_ms: 100
stages:
  - {name: a, dist: uniform, min_ms: 0, max_ms: 10}
  - {name: b, dist: uniform, min_ms: 0, max_ms: 10}
)");
    const auto r = compose(spec);
    // P(S > s) = (20 - s)^2 / 200 for s in [10, 20]: p99 = 20 - sqrt(2) = 18.586 ms.
    CHECK(r.p99_ms == Approx(20.0 - std::sqrt(2.0)).margin(0.02));
    CHECK(r.p50_ms == Approx(10.0).margin(0.02));
    CHECK(r.sum_of_p99_ms == Approx(19.8));
  }
  SECTION("two normals make a normal with the root-sum-square spread") {
    const auto spec = budget_from(R"(
budget: norm
speed_m_s: 10
freshness_budget_ms: 230
stages:
  - {name: a, dist: normal, mean_ms: 100, sd_ms: 10}
  - {name: b, dist: normal, mean_ms: 100, sd_ms: 10}
  - {name: c, dist: fixed, value_ms: 5}
)");
    const auto r = compose(spec);
    const double p99 = 205.0 + 2.326348 * std::sqrt(200.0);
    CHECK(r.p99_ms == Approx(p99).margin(0.05));
    CHECK(r.sum_of_p99_ms == Approx(2 * (100 + 23.26348) + 5).margin(0.01));
    CHECK_FALSE(r.closes);  // 237.9 ms > 230 ms
    CHECK(r.standoff_m == Approx(p99 / 100.0).margin(0.001));
  }
}

TEST_CASE("budget files with mistakes name file, line and key") {
  const auto message = [](const std::string& yaml) {
    try {
      (void)budget_from(yaml);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(
      message("budget: x\nspeed_m_s: 1\nfreshness_budget_ms: 10\nstages:\n  - {name: a, dist: fixed, valu_ms: 3}\n"),
      Catch::Contains("budget.yaml:5") && Catch::Contains("valu_ms"));
  CHECK_THAT(message("budget: x\nspeed_m_s: 1\nfreshness_budget_ms: -3\nstages: []\n"),
             Catch::Contains("budget.yaml:3") && Catch::Contains("freshness_budget_ms"));
  CHECK_THAT(message("budget: x\nspeed_m_s: 1\nfreshness_budget_ms: 3\nstages: []\n"), Catch::Contains("stages"));
  CHECK_THAT(message("budget: x\nspeed_m_s: 1\nfreshness_budget_ms: 3\nstages:\n  - {name: a, dist: fixed, value_ms: "
                     "1}\n  - {name: a, dist: fixed, value_ms: 2}\n"),
             Catch::Contains("budget.yaml:6") && Catch::Contains("stages[1].name"));
  CHECK_THAT(message("budget: x\nspeed_m_s: 1\nfreshness_budget_ms: 3\nstages:\n  - {name: a, from: missing.json}\n"),
             Catch::Contains("stages[0].from") && Catch::Contains("missing.json"));
}

TEST_CASE("a stage can come from a record's latency histogram") {
  const std::string record = test::source_path("tests/reports/data/all-plot-kinds.json");
  const auto spec =
      budget_from("budget: x\nspeed_m_s: 1\nfreshness_budget_ms: 30\nstages:\n  - {name: cam, from: " + record +
                  "}\n  - {name: link, dist: fixed, value_ms: 10}\n");
  const auto r = compose(spec);
  // The recorded histogram is symmetric about 2.5 ms (a Gaussian bump), so the sum's median is 12.5 ms.
  CHECK(r.stages[0].p50_ms == Approx(2.5).margin(0.05));
  CHECK(r.p50_ms == Approx(12.5).margin(0.05));
  CHECK(r.stages[0].source == record);
}

TEST_CASE("the p99 is a CI gate against a baseline budget record") {
  const auto base_spec = budget_from(
      "budget: gate\nspeed_m_s: 1\nfreshness_budget_ms: 100\nstages:\n  - {name: a, dist: normal, mean_ms: 20, sd_ms: "
      "2}\n");
  const auto wider_spec = budget_from(
      "budget: gate\nspeed_m_s: 1\nfreshness_budget_ms: 100\nstages:\n  - {name: a, dist: normal, mean_ms: 20, sd_ms: "
      "3}\n");
  const auto base = compose(base_spec);
  record::Provenance p;
  p.software_version = "test";
  auto rec = budget_record(base_spec, base, p, std::nullopt);
  rec.set_times("2026-01-01T00:00:00.000Z", "2026-01-01T00:00:00.000Z");
  const auto dir = test::scratch_dir("budget-gate");
  const auto path = rec.write(dir.string());
  CHECK(test::validate_record_json(rec.to_json(), "budget") == 0);

  const auto same = check_baseline(base, path, 1.0);
  CHECK(same.passed);
  CHECK(same.widened_pct == Approx(0.0).margin(1e-9));
  // p99 goes from 24.65 to 26.98 ms: 9.4 % wider.
  const auto wider = compose(wider_spec);
  const auto gate = check_baseline(wider, path, 5.0);
  CHECK_FALSE(gate.passed);
  CHECK(gate.widened_pct == Approx(100.0 * (2.326348 * 1.0) / (20 + 2.326348 * 2)).margin(0.1));
  CHECK(check_baseline(wider, path, 10.0).passed);
  auto gated = budget_record(wider_spec, wider, p, gate);
  gated.set_times("2026-01-01T00:00:00.000Z", "2026-01-01T00:00:00.000Z");
  CHECK(gated.outcome() == record::RecordOutcome::fail);
  CHECK(test::validate_record_json(gated.to_json(), "budget-gated") == 0);
  std::filesystem::remove_all(dir);
}
