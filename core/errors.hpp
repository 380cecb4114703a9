#pragma once
// The failure classes the CLI maps to exit codes: 2 bad input, 3 device/IO failure, 130 stopped by
// a signal.

#include <stdexcept>
#include <string>

namespace timerig {

/// Input the user can fix: a bad flag, a malformed record, a bench that lacks a device.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A device failed or went away. `lost` marks a disconnect mid-run: the procedure ends cleanly and
/// its record is flagged partial.
class DeviceError : public std::runtime_error {
 public:
  explicit DeviceError(const std::string& what, bool lost = false) : std::runtime_error(what), lost_(lost) {}
  [[nodiscard]] bool lost() const { return lost_; }

 private:
  bool lost_;
};

/// The run was asked to stop (Ctrl-C, SIGTERM, a watchdog) while a phase still needed time: the
/// procedure ends with what it has, its record partial with the reason "interrupted".
class Interrupted : public DeviceError {
 public:
  explicit Interrupted(const std::string& what = "interrupted") : DeviceError(what, /*lost=*/true) {}
};

namespace exit_code {
inline constexpr int ok = 0;
inline constexpr int out_of_limits = 1;
inline constexpr int bad_input = 2;
inline constexpr int device_failure = 3;
inline constexpr int interrupted = 130;  ///< 128 + SIGINT, as a shell reports a Ctrl-C
}  // namespace exit_code

}  // namespace timerig
