#pragma once
// Writes a bench description to a temporary file, for tests that vary ground truth.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include "tests/support/scratch_dir.hpp"

namespace timerig::test {

inline std::string write_bench(const std::string& tag, const std::string& yaml) {
  const auto path = scratch_dir("pps-" + tag) / "bench.yaml";
  std::ofstream(path) << yaml;
  return path.string();
}

}  // namespace timerig::test
