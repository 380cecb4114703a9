#pragma once
// The steps of `timerig demo`, one per procedure, run in order on one mocked bench.

#include <string>
#include <vector>

#include "session/session.hpp"

namespace timerig::cli {

struct DemoOptions {
  SessionOptions session;
  std::string airframe_path;
  std::string db_url;
};

struct DemoStepResult {
  std::string procedure;
  std::string record_path;
  std::string summary;
  int exit_code = 0;
};

int run_demo(const DemoOptions& options);

}  // namespace timerig::cli
