#pragma once
// A YAML node that remembers where it came from (file, key path), so that every accessor can fail
// with a message a bench engineer can act on:
//
//   fixtures/benches/lab.yaml:14:7: camera.mock.fps: got "-30", expected a number > 0
//
// Maps are closed: a reader lists the keys it understands with expect_keys(), and anything else is
// reported with its own line (a typo like `drift_pmm` must not silently fall back to a default).

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/config/config_error.hpp"

namespace timerig::config {

/// Accepted range of a number; bounds are inclusive unless marked exclusive.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range probability() { return {0.0, 1.0, false, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }
  [[nodiscard]] bool contains(double v) const;
  [[nodiscard]] std::string describe() const;
};

class ConfigNode {
 public:
  /// Parses a YAML file; syntax errors and unreadable files raise ConfigError naming the file.
  static ConfigNode load_file(const std::string& path);
  static ConfigNode from_string(const std::string& text, const std::string& source_name);

  [[nodiscard]] const std::string& file() const { return file_; }
  /// Dotted key path from the document root ("camera.mock.pipeline[1].median_ms").
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] int line() const { return node_.Mark().line + 1; }
  [[nodiscard]] const YAML::Node& raw() const { return node_; }

  [[nodiscard]] bool is_map() const { return node_.IsMap(); }
  [[nodiscard]] bool is_sequence() const { return node_.IsSequence(); }
  [[nodiscard]] bool is_scalar() const { return node_.IsScalar(); }
  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] std::vector<std::string> keys() const;

  /// Fails on the first key not in `allowed`, at that key's line.
  void expect_keys(std::initializer_list<std::string_view> allowed) const;
  void expect_keys(const std::vector<std::string>& allowed) const;
  /// Fails unless this node is a map (with what was found instead).
  void expect_map(std::string_view what = "a map of keys") const;

  [[nodiscard]] ConfigNode child(std::string_view key) const;
  [[nodiscard]] std::optional<ConfigNode> optional_child(std::string_view key) const;
  /// Elements of a sequence, each with its index in the path.
  [[nodiscard]] std::vector<ConfigNode> items() const;

  [[nodiscard]] double number(std::string_view key, Range range = {}) const;
  [[nodiscard]] double number_or(std::string_view key, double fallback, Range range = {}) const;
  [[nodiscard]] std::int64_t integer(std::string_view key, Range range = {}) const;
  [[nodiscard]] std::int64_t integer_or(std::string_view key, std::int64_t fallback, Range range = {}) const;
  [[nodiscard]] bool boolean(std::string_view key) const;
  [[nodiscard]] bool boolean_or(std::string_view key, bool fallback) const;
  [[nodiscard]] std::string string(std::string_view key) const;
  [[nodiscard]] std::string string_or(std::string_view key, std::string fallback) const;
  /// One of `choices`.
  [[nodiscard]] std::string choice(std::string_view key, std::initializer_list<std::string_view> choices) const;
  [[nodiscard]] std::string choice_or(std::string_view key, std::initializer_list<std::string_view> choices,
                                      std::string fallback) const;
  [[nodiscard]] std::vector<double> numbers(std::string_view key, Range range = {}) const;

  /// This node read as a scalar of the given kind (for sequence elements).
  [[nodiscard]] double as_number(Range range = {}) const;
  [[nodiscard]] std::string as_string() const;

  /// Raises a ConfigError at this node (or at `key` within it, when present).
  [[noreturn]] void fail(std::string_view key, const std::string& expected) const;
  [[noreturn]] void fail_here(const std::string& expected) const;

 private:
  ConfigNode(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}
  [[nodiscard]] std::string child_path(std::string_view key) const;
  [[nodiscard]] ConfigNode required(std::string_view key, const std::string& expected) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
};

/// What a node holds, for error messages: the scalar itself, or "a map", "a list", "nothing".
std::string describe_value(const YAML::Node& node);

}  // namespace timerig::config
