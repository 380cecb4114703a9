#pragma once
#include <string>

namespace timerig::test {
inline std::string source_path(const std::string& relative) { return std::string(TIMERIG_SOURCE_DIR) + "/" + relative; }
inline std::string binary_path(const std::string& relative) { return std::string(TIMERIG_BINARY_DIR) + "/" + relative; }
}  // namespace timerig::test
