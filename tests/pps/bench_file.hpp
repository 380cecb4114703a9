#pragma once
// Writes a bench description to a temporary file, for tests that vary ground truth.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace timerig::test {

inline std::string write_bench(const std::string& tag, const std::string& yaml) {
  const auto dir = std::filesystem::temp_directory_path() / "timerig-pps-tests";
  std::filesystem::create_directories(dir);
  const auto path = dir / (tag + "-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << yaml;
  return path.string();
}

}  // namespace timerig::test
