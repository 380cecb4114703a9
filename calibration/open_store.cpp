// Store URLs: which backend, where, and the rule that a password never travels on argv.

#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "calibration/backends.hpp"

namespace timerig::calibration {

namespace {

constexpr std::string_view kSqlite = "sqlite://";
constexpr std::string_view kPostgresql = "postgresql://";
constexpr std::string_view kPostgres = "postgres://";

bool starts_with(const std::string& s, std::string_view prefix) { return s.rfind(prefix, 0) == 0; }

/// A password on the command line shows in `ps`, shell history and CI logs.
void reject_password(const std::string& url, std::string_view scheme) {
  const std::string rest = url.substr(scheme.size());
  const std::string authority = rest.substr(0, rest.find_first_of("/?"));
  const auto at = authority.rfind('@');
  const bool in_userinfo = at != std::string::npos && authority.substr(0, at).find(':') != std::string::npos;
  const auto q = rest.find('?');
  const bool in_query = q != std::string::npos && (rest.find("?password=", q) != std::string::npos ||
                                                   rest.find("&password=", q) != std::string::npos);
  if (in_userinfo || in_query) {
    throw BadInput(
        "--db: the PostgreSQL URL carries a password; give it through PGPASSWORD or ~/.pgpass instead "
        "(a password on the command line shows in the process list and shell history)");
  }
}

}  // namespace

std::string numbered_placeholders(const std::string& sql) {
  std::string out;
  out.reserve(sql.size() + 16);
  int n = 0;
  for (const char c : sql) {
    if (c == '?') {
      out += fmt::format("${}", ++n);
    } else {
      out += c;
    }
  }
  return out;
}

std::string expand_ddl(std::string text, const Dialect& dialect) {
  const std::pair<std::string, const std::string*> tokens[] = {
      {"{id}", &dialect.id}, {"{real}", &dialect.real}, {"{blob}", &dialect.blob}, {"{now}", &dialect.now}};
  for (const auto& [token, spelled] : tokens) {
    for (auto pos = text.find(token); pos != std::string::npos; pos = text.find(token, pos + spelled->size())) {
      text.replace(pos, token.size(), *spelled);
    }
  }
  return text;
}

std::string default_store_url() {
  namespace fs = std::filesystem;
  fs::path base;
  const char* xdg = std::getenv("XDG_DATA_HOME");
  if (xdg != nullptr && *xdg != '\0' && fs::path(xdg).is_absolute()) {
    base = xdg;
  } else {
    const char* home = std::getenv("HOME");
    if (home == nullptr || *home == '\0') {
      throw BadInput(
          "--db: neither XDG_DATA_HOME nor HOME is set; name the store with --db sqlite:///path/file.sqlite");
    }
    base = fs::path(home) / ".local" / "share";
  }
  return std::string(kSqlite) + (base / "timerig" / "calibration.sqlite").string();
}

std::unique_ptr<Store> open_store(const std::string& url) { return open_store_at(url, kSchemaVersion); }

std::unique_ptr<Store> open_store_at(const std::string& url, int version) {
  std::unique_ptr<Store> store;
  if (starts_with(url, kSqlite)) {
    const std::string path = url.substr(kSqlite.size());
    if (path.empty() || path.back() == '/') {
      throw BadInput(fmt::format("--db: got \"{}\", expected sqlite:///path/file.sqlite", url));
    }
    store = make_sqlite_store(path);
  } else if (starts_with(url, kPostgresql) || starts_with(url, kPostgres)) {
    reject_password(url, starts_with(url, kPostgresql) ? kPostgresql : kPostgres);
    store = make_postgres_store(url);
  } else {
    throw BadInput(
        fmt::format("--db: got \"{}\", expected sqlite:///path/file.sqlite or postgresql://user@host/db", url));
  }
  store->migrate(version);
  return store;
}

}  // namespace timerig::calibration
