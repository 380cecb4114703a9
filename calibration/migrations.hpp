#pragma once
// The schema as an ordered list of migrations. A database records the versions applied to it in
// schema_migrations; opening it applies the missing ones in one transaction. Migrations are only
// ever appended: an applied migration is never edited.

#include <string>
#include <vector>

namespace timerig::calibration {

struct Migration {
  int version;
  std::string description;
  /// DDL with "{id}" (auto-increment primary key) and "{real}" spelled per dialect.
  std::string ddl;
  /// Tables to make append-only after the DDL ran.
  std::vector<std::string> append_only_tables;
  /// Append-only tables whose stored rows the DDL rewrites: their guard is lifted for the
  /// migration alone (inside its transaction) and put back after.
  std::vector<std::string> rewritten_tables = {};
};

const std::vector<Migration>& migrations();

}  // namespace timerig::calibration
