#include "core/progress/progress.hpp"

#include <unistd.h>

#include <algorithm>

#include <fmt/format.h>

namespace timerig {

Progress::Progress(std::string label, double total, bool interactive, bool quiet, std::FILE* out)
    : label_(std::move(label)), total_(total > 0 ? total : 1.0), interactive_(interactive), quiet_(quiet), out_(out) {}

Progress::~Progress() {
  if (!finished_ && interactive_ && !quiet_ && last_width_ >= 0) {
    fmt::print(out_, "\n");
  }
}

bool Progress::stderr_is_terminal() { return isatty(STDERR_FILENO) == 1; }

void Progress::update(double done, const std::string& detail) {
  if (quiet_ || finished_) {
    return;
  }
  const double fraction = std::clamp(done / total_, 0.0, 1.0);
  if (interactive_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    if (filled == last_width_ && detail.empty()) {
      return;
    }
    last_width_ = filled;
    fmt::print(out_, "\r{:<14} [{}{}] {:3.0f}% {}\x1b[K", label_, std::string(static_cast<std::size_t>(filled), '#'),
               std::string(static_cast<std::size_t>(kWidth - filled), '.'), fraction * 100, detail);
    std::fflush(out_);
    return;
  }
  const int decile = static_cast<int>(fraction * 10);
  if (decile > last_decile_) {
    last_decile_ = decile;
    fmt::print(out_, "{}: {:.0f}%{}{}\n", label_, decile * 10.0, detail.empty() ? "" : " ", detail);
  }
}

void Progress::finish(const std::string& detail) {
  if (quiet_ || finished_) {
    finished_ = true;
    return;
  }
  if (interactive_) {
    fmt::print(out_, "\r{:<14} done {}\x1b[K\n", label_, detail);
  } else {
    fmt::print(out_, "{}: done{}{}\n", label_, detail.empty() ? "" : " ", detail);
  }
  finished_ = true;
}

}  // namespace timerig
