// Bad bench input must fail with file, line, key, value and what was expected: the engineer fixing
// a bench file has nothing else to go on.

#include <catch2/catch.hpp>

#include "core/config/bench.hpp"
#include "core/config/config_error.hpp"
#include "core/errors.hpp"
#include "tests/support/paths.hpp"

using namespace timerig;
using namespace timerig::config;

namespace {
ConfigError error_of(const std::string& yaml) {
  try {
    const Bench b = Bench::parse(ConfigNode::from_string(yaml, "bad.yaml"));
    // Device-level checks a backend would run, exercised through the same accessors.
    if (b.has("rig")) {
      const auto mock = b.device("rig").mock();
      if (mock) {
        mock->expect_keys({"offset_s", "drift_ppm", "link"});
        (void)mock->number_or("drift_ppm", 0, Range::between(-1000, 1000));
        if (const auto link = mock->optional_child("link")) {
          (void)link->number_or("spike_prob", 0, Range::probability());
          (void)link->numbers("spike_ms", Range::non_negative());
        }
      }
    }
  } catch (const ConfigError& e) {
    return e;
  }
  FAIL("expected a ConfigError for:\n" << yaml);
  throw std::logic_error("unreachable");
}
}  // namespace

TEST_CASE("the shipped benches load") {
  const Bench b = Bench::load(test::source_path("fixtures/benches/mock.yaml"));
  CHECK(b.name() == "mock-bench");
  CHECK(b.device("camera").driver == "mock");
  CHECK(b.fully_simulated());
  CHECK(b.seed() == 42U);
}

TEST_CASE("bad bench files are named by file, line, key, value and expectation") {
  SECTION("1: a YAML syntax error gives its line") {
    const auto e = error_of("bench: x\nrig: {driver: sim\n");
    CHECK(e.file() == "bad.yaml");
    CHECK(e.line() >= 2);
    CHECK_THAT(e.what(), Catch::Contains("invalid YAML"));
  }
  SECTION("2: an unknown top-level key") {
    const auto e = error_of("bench: x\ncamerra: {driver: mock}\n");
    CHECK(e.line() == 2);
    CHECK(e.key() == "camerra");
    CHECK_THAT(e.what(), Catch::Contains("unknown key") && Catch::Contains("camera"));
  }
  SECTION("3: a missing bench name") {
    const auto e = error_of("rig: {driver: sim}\n");
    CHECK(e.key() == "bench");
    CHECK_THAT(e.what(), Catch::Contains("missing"));
  }
  SECTION("4: a device without a driver") {
    const auto e = error_of("bench: x\nrig:\n  serial: R1\n");
    CHECK(e.key() == "rig.driver");
    CHECK(e.line() == 3);
  }
  SECTION("5: a device section that is not a map") {
    const auto e = error_of("bench: x\ncamera: mock\n");
    CHECK(e.key() == "camera");
    CHECK(e.value() == "\"mock\"");
    CHECK_THAT(e.what(), Catch::Contains("driver"));
  }
  SECTION("6: a number of the wrong type") {
    const auto e = error_of("bench: x\nrig:\n  driver: sim\n  mock:\n    drift_ppm: fast\n");
    CHECK(e.key() == "rig.mock.drift_ppm");
    CHECK(e.line() == 5);
    CHECK(e.value() == "\"fast\"");
    CHECK_THAT(e.what(), Catch::Contains("expected a number in [-1000, 1000]"));
  }
  SECTION("7: a value out of range") {
    const auto e = error_of("bench: x\nrig: {driver: sim, mock: {drift_ppm: 5000}}\n");
    CHECK(e.key() == "rig.mock.drift_ppm");
    CHECK(e.value() == "\"5000\"");
  }
  SECTION("8: an unknown key inside a mock block (a typo)") {
    const auto e = error_of("bench: x\nrig:\n  driver: sim\n  mock:\n    drift_pmm: 3\n");
    CHECK(e.key() == "rig.mock.drift_pmm");
    CHECK(e.line() == 5);
    CHECK_THAT(e.what(), Catch::Contains("known here: offset_s, drift_ppm, link"));
  }
  SECTION("9: a probability above one") {
    const auto e = error_of("bench: x\nrig: {driver: sim, mock: {link: {spike_prob: 1.5, spike_ms: [1, 2]}}}\n");
    CHECK(e.key() == "rig.mock.link.spike_prob");
    CHECK_THAT(e.what(), Catch::Contains("[0, 1]"));
  }
  SECTION("10: a list element of the wrong type") {
    const auto e = error_of("bench: x\nrig: {driver: sim, mock: {link: {spike_ms: [20, lots]}}}\n");
    CHECK(e.key() == "rig.mock.link.spike_ms[1]");
    CHECK(e.value() == "\"lots\"");
  }
  SECTION("11: a list where a scalar belongs") {
    const auto e = error_of("bench: [a, b]\n");
    CHECK(e.key() == "bench");
    CHECK(e.value() == "a list");
  }
  SECTION("12: an empty file") {
    const auto e = error_of("");
    CHECK_THAT(e.what(), Catch::Contains("empty"));
  }
  SECTION("13: a negative seed") {
    const auto e = error_of("bench: x\nseed: -4\n");
    CHECK(e.key() == "seed");
    CHECK_THAT(e.what(), Catch::Contains("integer"));
  }
}

TEST_CASE("a missing file and a missing device section are clear errors") {
  CHECK_THROWS_WITH(Bench::load("/nonexistent/bench.yaml"),
                    Catch::Contains("/nonexistent/bench.yaml") && Catch::Contains("cannot open"));
  const Bench b = Bench::parse(ConfigNode::from_string("bench: x\n", "mini.yaml"));
  CHECK_THROWS_AS(b.device("camera"), BadInput);
  CHECK_THROWS_WITH(b.device("camera"), Catch::Contains("mini.yaml") && Catch::Contains("camera"));
}
