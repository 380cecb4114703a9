#pragma once
// The backends' constructors, for open_store only.

#include <memory>
#include <string>

#include "calibration/store.hpp"

namespace timerig::calibration {

/// open_store, migrating only up to `version`: the stores an older timerig wrote, for the tests
/// of the migrations that follow.
std::unique_ptr<Store> open_store_at(const std::string& url, int version);

/// Opens an SQLite file (created when missing) without migrating it.
std::unique_ptr<Store> make_sqlite_store(const std::string& path);
/// Connects to PostgreSQL with a libpq connection URI without migrating.
std::unique_ptr<Store> make_postgres_store(const std::string& uri);

/// Replaces each '?' placeholder with the dialect's "$1", "$2", ... (the store's statements carry
/// no '?' inside literals).
std::string numbered_placeholders(const std::string& sql);

/// How one dialect spells the tokens of the store's statements.
struct Dialect {
  std::string id;    ///< "{id}": an auto-increment primary key
  std::string real;  ///< "{real}": a double
  std::string blob;  ///< "{blob}": bytes
  std::string now;   ///< "{now}": the database's UTC clock as ISO 8601 text
};

/// "{id}", "{real}", "{blob}", "{now}" spelled by one dialect.
std::string expand_ddl(std::string text, const Dialect& dialect);

}  // namespace timerig::calibration
