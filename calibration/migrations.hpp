#pragma once
// The schema as an ordered list of migrations. A database records the versions applied to it in
// schema_migrations; opening it applies the missing ones in one transaction. Migrations are only
// ever appended: an applied migration is never edited.

#include <functional>
#include <string>
#include <vector>

#include "calibration/store.hpp"

namespace timerig::calibration {

/// Runs one statement inside the migration's transaction ('?' placeholders).
using RunSql = std::function<std::vector<Store::SqlRow>(const std::string& sql, const std::vector<Store::SqlValue>&)>;

struct Migration {
  int version;
  std::string description;
  /// DDL with "{id}" (auto-increment primary key), "{real}" and "{blob}" spelled per dialect.
  std::string ddl;
  /// Tables to make append-only after the DDL ran.
  std::vector<std::string> append_only_tables;
  /// Moves the rows already stored into the new tables, after the DDL (none when empty).
  std::function<void(const RunSql&)> convert = {};
  /// DDL after `convert`: drops what the rows moved out of.
  std::string ddl_after = {};
  /// Append-only tables whose rows this migration rewrites (a column it derives for the rows
  /// already stored): their guards are lifted for the migration's transaction only.
  std::vector<std::string> rewritten_tables = {};
};

const std::vector<Migration>& migrations();

}  // namespace timerig::calibration
