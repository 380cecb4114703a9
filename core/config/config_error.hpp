#pragma once
// Bad input is named precisely: file, line, key, the value found and what was expected (a typo must
// never fall back to a default silently).

#include <stdexcept>
#include <string>

namespace timerig::config {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, int column, std::string key, std::string value, std::string expected);

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] int column() const { return column_; }
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] const std::string& value() const { return value_; }
  [[nodiscard]] const std::string& expected() const { return expected_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_;
  std::string value_;
  std::string expected_;
};

}  // namespace timerig::config
