#pragma once
// A fresh database on the benchmarks' throw-away PostgreSQL server (with_postgres.sh).

#include <libpq-fe.h>

#include <string>

#include <fmt/format.h>

namespace timerig::test {

/// Drops and creates database `name` through `admin_url`; returns its URL.
inline std::string fresh_database(const std::string& admin_url, const std::string& name) {
  PGconn* conn = PQconnectdb(admin_url.c_str());
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);  // "does not exist, skipping"
  for (const auto& sql :
       {fmt::format("DROP DATABASE IF EXISTS {} WITH (FORCE)", name), fmt::format("CREATE DATABASE {}", name)}) {
    PQclear(PQexec(conn, sql.c_str()));
  }
  PQfinish(conn);
  return admin_url.substr(0, admin_url.rfind('/') + 1) + name;
}

}  // namespace timerig::test
