#pragma once
// Test processes run side by side (ctest -j, a sanitizer build next to the normal one), so none of
// them may write under a fixed name another one could be removing: each asks for a fresh directory.

#include <stdlib.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace timerig::test {

namespace detail {
/// Removes this process's scratch directories when it exits.
class ScratchDirectories {
 public:
  ScratchDirectories(const ScratchDirectories&) = delete;
  ScratchDirectories& operator=(const ScratchDirectories&) = delete;
  static ScratchDirectories& instance() {
    static ScratchDirectories dirs;
    return dirs;
  }
  void add(const std::filesystem::path& dir) {
    const std::lock_guard lock(mutex_);
    dirs_.push_back(dir);
  }
  ~ScratchDirectories() {
    for (const auto& dir : dirs_) {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  }

 private:
  ScratchDirectories() = default;
  std::mutex mutex_;
  std::vector<std::filesystem::path> dirs_;
};
}  // namespace detail

/// A new, empty directory `<tmp>/timerig-<tag>-XXXXXX`, unique to this call and removed at exit.
inline std::filesystem::path scratch_dir(const std::string& tag) {
  std::string name = (std::filesystem::temp_directory_path() / ("timerig-" + tag + "-XXXXXX")).string();
  if (::mkdtemp(name.data()) == nullptr) {
    throw std::system_error(errno, std::generic_category(), "cannot create scratch directory " + name);
  }
  detail::ScratchDirectories::instance().add(name);
  return name;
}

}  // namespace timerig::test
