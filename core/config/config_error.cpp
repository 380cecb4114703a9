#include "core/config/config_error.hpp"

#include <fmt/format.h>

namespace timerig::config {

namespace {
std::string compose(const std::string& file, int line, int column, const std::string& key, const std::string& value,
                    const std::string& expected) {
  std::string where = file;
  if (line > 0) {
    where += fmt::format(":{}:{}", line, column);
  }
  if (key.empty()) {
    return fmt::format("{}: {}", where, expected);
  }
  if (value.empty()) {
    return fmt::format("{}: {}: expected {}", where, key, expected);
  }
  return fmt::format("{}: {}: got {}, expected {}", where, key, value, expected);
}
}  // namespace

ConfigError::ConfigError(std::string file, int line, int column, std::string key, std::string value,
                         std::string expected)
    : std::runtime_error(compose(file, line, column, key, value, expected)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)),
      value_(std::move(value)),
      expected_(std::move(expected)) {}

}  // namespace timerig::config
