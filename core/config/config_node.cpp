#include "core/config/config_node.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace timerig::config {

namespace {
std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) {
    out += out.empty() ? item : ", " + item;
  }
  return out;
}
}  // namespace

bool Range::contains(double v) const {
  if (std::isnan(v)) {
    return false;
  }
  const bool above = min_exclusive ? v > min : v >= min;
  const bool below = max_exclusive ? v < max : v <= max;
  return above && below;
}

std::string Range::describe() const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return fmt::format("a number in {}{}, {}{}", min_exclusive ? "(" : "[", min, max, max_exclusive ? ")" : "]");
  }
  if (has_min) {
    return fmt::format("a number {} {}", min_exclusive ? ">" : ">=", min);
  }
  if (has_max) {
    return fmt::format("a number {} {}", max_exclusive ? "<" : "<=", max);
  }
  return "a number";
}

std::string describe_value(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) {
    return "nothing";
  }
  if (node.IsMap()) {
    return "a map";
  }
  if (node.IsSequence()) {
    return "a list";
  }
  return fmt::format("\"{}\"", node.Scalar());
}

ConfigNode ConfigNode::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw ConfigError(path, 0, 0, "", "", "cannot open the file for reading");
  }
  std::stringstream text;
  text << in.rdbuf();
  return from_string(text.str(), path);
}

ConfigNode ConfigNode::from_string(const std::string& text, const std::string& source_name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsDefined() || root.IsNull()) {
      throw ConfigError(source_name, 1, 1, "", "", "the file is empty: expected a YAML map");
    }
    return ConfigNode(root, source_name, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name, e.mark.line + 1, e.mark.column + 1, "", "", fmt::format("invalid YAML: {}", e.msg));
  }
}

std::string ConfigNode::child_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
}

bool ConfigNode::has(std::string_view key) const {
  if (!node_.IsMap()) {
    return false;
  }
  const YAML::Node child = node_[std::string(key)];
  return child.IsDefined() && !child.IsNull();
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (node_.IsMap()) {
    for (const auto& kv : node_) {
      out.push_back(kv.first.as<std::string>());
    }
  }
  return out;
}

void ConfigNode::fail(std::string_view key, const std::string& expected) const {
  if (node_.IsMap()) {
    const YAML::Node child = node_[std::string(key)];
    if (child.IsDefined()) {
      throw ConfigError(file_, child.Mark().line + 1, child.Mark().column + 1, child_path(key), describe_value(child),
                        expected);
    }
  }
  throw ConfigError(file_, node_.Mark().line + 1, node_.Mark().column + 1, child_path(key), "",
                    expected + " (the key is missing)");
}

void ConfigNode::fail_here(const std::string& expected) const {
  throw ConfigError(file_, node_.Mark().line + 1, node_.Mark().column + 1, path_.empty() ? "(document)" : path_,
                    describe_value(node_), expected);
}

void ConfigNode::expect_map(std::string_view what) const {
  if (!node_.IsMap()) {
    fail_here(std::string(what));
  }
}

void ConfigNode::expect_keys(std::initializer_list<std::string_view> allowed) const {
  std::vector<std::string> list;
  for (const auto key : allowed) {
    list.emplace_back(key);
  }
  expect_keys(list);
}

void ConfigNode::expect_keys(const std::vector<std::string>& allowed) const {
  expect_map();
  for (const auto& kv : node_) {
    const auto key = kv.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      throw ConfigError(file_, kv.first.Mark().line + 1, kv.first.Mark().column + 1, child_path(key), "",
                        fmt::format("a known key (unknown key; known here: {})", join(allowed)));
    }
  }
}

ConfigNode ConfigNode::required(std::string_view key, const std::string& expected) const {
  if (!has(key)) {
    fail(key, expected);
  }
  return ConfigNode(node_[std::string(key)], file_, child_path(key));
}

ConfigNode ConfigNode::child(std::string_view key) const { return required(key, "a value"); }

std::optional<ConfigNode> ConfigNode::optional_child(std::string_view key) const {
  if (!has(key)) {
    return std::nullopt;
  }
  return ConfigNode(node_[std::string(key)], file_, child_path(key));
}

std::vector<ConfigNode> ConfigNode::items() const {
  if (!node_.IsSequence()) {
    fail_here("a list");
  }
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.push_back(ConfigNode(node_[i], file_, fmt::format("{}[{}]", path_, i)));
  }
  return out;
}

double ConfigNode::as_number(Range range) const {
  if (!node_.IsScalar()) {
    fail_here(range.describe());
  }
  double v = 0.0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail_here(range.describe());
  }
  if (!std::isfinite(v) || !range.contains(v)) {
    fail_here(range.describe());
  }
  return v;
}

std::string ConfigNode::as_string() const {
  if (!node_.IsScalar()) {
    fail_here("a string");
  }
  return node_.Scalar();
}

double ConfigNode::number(std::string_view key, Range range) const {
  return required(key, range.describe()).as_number(range);
}

double ConfigNode::number_or(std::string_view key, double fallback, Range range) const {
  return has(key) ? number(key, range) : fallback;
}

std::int64_t ConfigNode::integer(std::string_view key, Range range) const {
  const ConfigNode n = required(key, "an integer");
  std::string expected = "an integer";
  if (std::isfinite(range.min) || std::isfinite(range.max)) {
    expected += " (" + range.describe() + ")";
  }
  std::int64_t v = 0;
  try {
    v = n.node_.as<std::int64_t>();
  } catch (const YAML::Exception&) {
    n.fail_here(expected);
  }
  if (!range.contains(static_cast<double>(v))) {
    n.fail_here(expected);
  }
  return v;
}

std::int64_t ConfigNode::integer_or(std::string_view key, std::int64_t fallback, Range range) const {
  return has(key) ? integer(key, range) : fallback;
}

bool ConfigNode::boolean(std::string_view key) const {
  const ConfigNode n = required(key, "true or false");
  try {
    return n.node_.as<bool>();
  } catch (const YAML::Exception&) {
    n.fail_here("true or false");
  }
}

bool ConfigNode::boolean_or(std::string_view key, bool fallback) const { return has(key) ? boolean(key) : fallback; }

std::string ConfigNode::string(std::string_view key) const { return required(key, "a string").as_string(); }

std::string ConfigNode::string_or(std::string_view key, std::string fallback) const {
  return has(key) ? string(key) : std::move(fallback);
}

std::string ConfigNode::choice(std::string_view key, std::initializer_list<std::string_view> choices) const {
  std::vector<std::string> names;
  for (const auto c : choices) {
    names.emplace_back(c);
  }
  const std::string expected = "one of: " + join(names);
  const ConfigNode n = required(key, expected);
  if (!n.node_.IsScalar() || std::find(names.begin(), names.end(), n.node_.Scalar()) == names.end()) {
    n.fail_here(expected);
  }
  return n.node_.Scalar();
}

std::string ConfigNode::choice_or(std::string_view key, std::initializer_list<std::string_view> choices,
                                  std::string fallback) const {
  return has(key) ? choice(key, choices) : std::move(fallback);
}

std::vector<double> ConfigNode::numbers(std::string_view key, Range range) const {
  const ConfigNode n = required(key, "a list of numbers");
  if (!n.node_.IsSequence()) {
    n.fail_here("a list of numbers");
  }
  std::vector<double> out;
  for (const auto& item : n.items()) {
    out.push_back(item.as_number(range));
  }
  return out;
}

}  // namespace timerig::config
