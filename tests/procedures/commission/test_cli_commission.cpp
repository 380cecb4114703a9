// `timerig commission` end to end with the built binary: two commissionings of the mock quad are
// both in `timerig db history`; a unit whose tau changed is named by `timerig db drift`.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;

namespace {
struct Run {
  int status = 0;
  std::string out;
};

Run run(const std::filesystem::path& /*dir*/, const std::string& args) {
  const auto r = test::run_timerig(args);
  return {r.exit_code, r.out + r.err};
}
}  // namespace

TEST_CASE("cli: commission twice, both in db history, a changed tau shows in db drift") {
  const auto dir = test::scratch_dir("cli-commission");
  const std::string url = "sqlite://" + (dir / "cal.sqlite").string();
  const std::string bench = test::source_path("fixtures/benches/mock.yaml");
  const std::string airframe = test::source_path("fixtures/airframes/quad-mock.yaml");
  auto commission = [&](const std::string& af, int seed) {
    return run(dir, fmt::format("commission --bench {} --airframe {} --out {} --seed {} --yes --db {}", bench, af,
                                (dir / "out").string(), seed, url));
  };

  // Without --yes and without a terminal to ask on, nothing spins.
  const Run refused =
      run(dir, fmt::format("commission --bench {} --airframe {} --out {}", bench, airframe, (dir / "out").string()));
  CHECK(refused.status == 2);
  CHECK_THAT(refused.out, Catch::Contains("--yes"));

  const Run first = commission(airframe, 1);
  INFO(first.out);
  REQUIRE(first.status == 0);
  CHECK_THAT(first.out, Catch::Contains("12 value(s) of 4 unit(s)"));
  REQUIRE(commission(airframe, 2).status == 0);
  const Run history = run(dir, fmt::format("db --db {} --json history MOT-A1003", url));
  REQUIRE(history.status == 0);
  CHECK(nlohmann::json::parse(history.out).size() == 2);

  std::string yaml = test::slurp(airframe);
  const std::string before = "tau_up_ms: 30, tau_down_ms: 52";
  REQUIRE(yaml.find(before) != std::string::npos);
  yaml.replace(yaml.find(before), before.size(), "tau_up_ms: 45, tau_down_ms: 52");
  const auto changed = dir / "changed.yaml";
  std::ofstream(changed) << yaml;
  const Run third = commission(changed.string(), 3);
  REQUIRE(third.status == 0);
  CHECK_THAT(third.out, Catch::Contains("moved since last commissioning: MOT-A1003 (front_left) tau_up_ms"));

  const Run drift = run(dir, fmt::format("db --db {} --json drift", url));
  CHECK(drift.status == 1);  // something drifted
  std::vector<std::string> named;
  for (const auto& f : nlohmann::json::parse(drift.out)) {
    if (f.value("against", "") == "previous") {
      named.push_back(f.value("key", ""));
    }
  }
  CHECK(named == std::vector<std::string>{"MOT-A1003"});
  std::filesystem::remove_all(dir);
}

TEST_CASE("cli: commission on the demo bench rides out frames its sim link loses (seeds 501 and 511)") {
  // Under these seeds the link loses a configure-input command or its answer; the client sends it
  // again until it is answered, and the rig runs it once.
  const auto dir =
      std::filesystem::temp_directory_path() / ("timerig-cli-commission-loss-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const int seed : {501, 511}) {
    const Run r =
        run(dir, fmt::format("commission --bench {} --airframe {} --out {} --seed {} --yes",
                             test::source_path("fixtures/benches/mock.yaml"),
                             test::source_path("fixtures/airframes/quad-mock.yaml"), (dir / "out").string(), seed));
    INFO("seed " << seed << ": " << r.out);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, !Catch::Contains("no answer"));
  }
  std::filesystem::remove_all(dir);
}
