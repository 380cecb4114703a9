#pragma once
// The backends' constructors, for open_store only.

#include <memory>
#include <string>

#include "calibration/store.hpp"

namespace timerig::calibration {

/// Opens an SQLite file (created when missing) without migrating it.
std::unique_ptr<Store> make_sqlite_store(const std::string& path);
/// Connects to PostgreSQL with a libpq connection URI without migrating.
std::unique_ptr<Store> make_postgres_store(const std::string& uri);

/// Replaces each '?' placeholder with the dialect's "$1", "$2", ... (the store's statements carry
/// no '?' inside literals).
std::string numbered_placeholders(const std::string& sql);

/// "{id}", "{real}", "{now}" spelled by one dialect.
std::string expand_ddl(std::string text, const std::string& id, const std::string& real, const std::string& now);

}  // namespace timerig::calibration
