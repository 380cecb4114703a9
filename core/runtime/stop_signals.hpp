#pragma once
// SIGINT and SIGTERM ask the running procedure to stop: the handler only sets an atomic flag, and
// every Runtime polls it as it polls its own stop requests (between the slices of each wait), so a
// procedure ends at its next step with its motors commanded to zero, its outputs disarmed and a
// partial record of what came before, whatever it was doing when the signal came.

#include <csignal>

namespace timerig {

class StopSignals {
 public:
  /// Installs the handlers for as long as this object lives; the previous ones come back after.
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// A stop signal came (since the handlers were installed, or since clear()).
  [[nodiscard]] static bool raised();
  /// The signal that came (SIGINT, SIGTERM), or 0.
  [[nodiscard]] static int signal_number();
  /// Forgets a signal that came: for tests, and for a caller that has answered it.
  static void clear();
  /// Acts as if `sig` had come (what a test does instead of kill).
  static void raise_for_test(int sig = SIGINT);

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace timerig
