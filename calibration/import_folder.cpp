#include "calibration/import_folder.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include <fmt/format.h>

namespace timerig::calibration {

FolderImport import_folder(Store& store, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw BadInput(fmt::format("{}: not a folder of records", dir));
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  FolderImport out;
  for (const auto& path : files) {
    std::ifstream in(path);
    const auto j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("record_id") || !j.contains("schema_version") || !j["record_id"].is_string()) {
      continue;  // not a record (a report's data, a bench dump)
    }
    if (store.contains_record(j["record_id"].get<std::string>())) {
      ++out.already_stored;
      continue;
    }
    try {
      out.values += store.import_record(j).values_stored;
    } catch (const BadInput& e) {
      throw BadInput(fmt::format("{}: {}", path.string(), e.what()));
    }
    ++out.imported;
  }
  return out;
}

}  // namespace timerig::calibration
