#pragma once
// Runs the built `timerig` as a user would, from a test: arguments as one shell-quoted string,
// stdin from /dev/null, stdout and stderr captured apart (each in its own scratch folder).

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/support/paths.hpp"
#include "tests/support/scratch_dir.hpp"

namespace timerig::test {

struct CliResult {
  int exit_code = -1;  ///< -1 when the process did not exit normally
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// `timerig ARGS`, with what it printed.
inline CliResult run_timerig(const std::string& args) {
  const auto dir = scratch_dir("cli");
  const auto out = dir / "stdout";
  const auto err = dir / "stderr";
  const std::string cmd =
      binary_path("timerig") + " " + args + " <" + "/dev/null >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

}  // namespace timerig::test
