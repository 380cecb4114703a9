#pragma once
// Progress of a long procedure: a redrawn bar on a terminal, plain lines otherwise (CI logs, pipes).

#include <cstdio>
#include <string>

namespace timerig {

class Progress {
 public:
  /// `interactive`: draw a bar (stderr is a terminal); otherwise print a line every 10 %.
  /// `quiet`: print nothing.
  Progress(std::string label, double total, bool interactive, bool quiet, std::FILE* out = stderr);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();

  void update(double done, const std::string& detail = "");
  void finish(const std::string& detail = "");

  /// True when stderr is a terminal.
  static bool stderr_is_terminal();

 private:
  std::string label_;
  double total_;
  bool interactive_;
  bool quiet_;
  std::FILE* out_;
  int last_decile_ = -1;
  int last_width_ = -1;
  bool finished_ = false;
};

}  // namespace timerig
