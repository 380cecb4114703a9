#pragma once
// Writes a bench (or any YAML) description to a fresh scratch folder, for tests that vary ground
// truth: the file is read back the way the CLI reads it, through the bench parser and the devices'
// own checks.

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/scratch_dir.hpp"

namespace timerig::test {

/// `<scratch>/<tag>.yaml` holding `yaml`; returns its path.
inline std::string write_bench(const std::string& tag, const std::string& yaml) {
  const auto path = scratch_dir("bench-" + tag) / (tag + ".yaml");
  std::ofstream(path) << yaml;
  return path.string();
}

}  // namespace timerig::test
