#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/config/config_error.hpp"
#include "procedures/conditions/load_generators.hpp"

using namespace timerig;

namespace {
config::Bench bench_with(const std::string& load) {
  return config::Bench::parse(
      config::ConfigNode::from_string("bench: b\nrig: {driver: sim, serial: S}\n" + load, "bench.yaml"));
}
}  // namespace

TEST_CASE("the load section is read with file:line:key errors") {
  const auto spec =
      procedures::conditions::parse_load(bench_with("load: {cpu_threads: 2, memory_mb: 8, io_mb_s: 1}\n"));
  CHECK(spec.cpu_threads == 2);
  CHECK(spec.describe() == "2 cpu threads, 8 MB memory, 1 MB/s io");
  CHECK(procedures::conditions::parse_load(bench_with("")).empty());
  try {
    (void)procedures::conditions::parse_load(bench_with("load:\n  cpu_thread: 2\n"));
    FAIL("a misspelt key must fail");
  } catch (const config::ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains("bench.yaml:4") && Catch::Contains("cpu_thread"));
  }
}

TEST_CASE("real load generators run their stressors until stopped") {
  procedures::conditions::LoadSpec spec;
  spec.cpu_threads = 1;
  spec.memory_mb = 4;
  spec.io_mb_s = 4;
  spec.io_dir = std::filesystem::temp_directory_path().string();
  std::uint64_t cpu = 0, mem = 0, io = 0;
  {
    procedures::conditions::LoadGenerators load(spec);
    CHECK(load.threads() == 3);
    // Wait (bounded) for each stressor to show work; the test asserts they run, not how fast.
    for (int i = 0;
         i < 200 && (load.cpu_iterations() == 0 || load.memory_bytes_touched() == 0 || load.io_bytes_written() == 0);
         ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    cpu = load.cpu_iterations();
    mem = load.memory_bytes_touched();
    io = load.io_bytes_written();
  }
  CHECK(cpu > 0);
  CHECK(mem >= 4U * 1024 * 1024);
  CHECK(io > 0);
}
