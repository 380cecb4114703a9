#pragma once
// Validates a record against fixtures/schema/record.schema.json with Debian's python3-jsonschema.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/paths.hpp"
#include "tests/support/scratch_dir.hpp"

namespace timerig::test {

/// Returns the validator's exit code (0 = valid). The record is written to a temporary file.
inline int validate_record_json(const nlohmann::json& record, const std::string& tag) {
  const auto path = scratch_dir("schema-" + tag) / "record.json";
  {
    std::ofstream out(path);
    out << record.dump(2);
  }
  const std::string cmd = "/usr/bin/python3 " + source_path("tests/support/validate_records.py") + " " +
                          source_path("fixtures/schema/record.schema.json") + " " + path.string();
  const int status = std::system(cmd.c_str());
  std::filesystem::remove(path);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 99;
}

}  // namespace timerig::test
