#pragma once
// Records name their procedure in snake_case ("clock_sync", "trigger_sync", "pipeline_latency").
// Records written before that spelled two of them with hyphens; whoever reads a record (the
// calibration store's import, the reports) takes either spelling through these.

#include <string>

#include <nlohmann/json.hpp>

namespace timerig::record {

/// The current name of a procedure name as any record spelled it ("trigger-sync" -> "trigger_sync").
inline std::string current_procedure_name(const std::string& name) {
  if (name == "trigger-sync") {
    return "trigger_sync";
  }
  if (name == "pipeline-latency") {
    return "pipeline_latency";
  }
  return name;
}

/// The record with its procedure name in the current spelling (unchanged when it has it already).
inline nlohmann::json with_current_procedure_name(nlohmann::json record) {
  if (record.is_object() && record.contains("procedure") && record["procedure"].is_object() &&
      record["procedure"].contains("name") && record["procedure"]["name"].is_string()) {
    auto& name = record["procedure"]["name"];
    name = current_procedure_name(name.get<std::string>());
  }
  return record;
}

}  // namespace timerig::record
