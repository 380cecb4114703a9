#pragma once
// Durations are integer nanoseconds everywhere (no rounding drift, exact sums). std::chrono gives us the arithmetic and
// keeps seconds/milliseconds literals honest; helpers below convert at the edges (YAML, JSON, printing).

#include <chrono>
#include <cmath>
#include <cstdint>

namespace timerig {

using Duration = std::chrono::duration<std::int64_t, std::nano>;

constexpr Duration nanoseconds(std::int64_t ns) { return Duration{ns}; }
constexpr Duration microseconds(std::int64_t us) { return Duration{us * 1000}; }
constexpr Duration milliseconds(std::int64_t ms) { return Duration{ms * 1000000}; }
constexpr Duration seconds(std::int64_t s) { return Duration{s * 1000000000}; }

/// Rounds a floating-point amount of seconds to the nearest nanosecond.
inline Duration from_seconds(double s) { return Duration{static_cast<std::int64_t>(std::llround(s * 1e9))}; }
inline Duration from_milliseconds(double ms) { return Duration{static_cast<std::int64_t>(std::llround(ms * 1e6))}; }
inline Duration from_microseconds(double us) { return Duration{static_cast<std::int64_t>(std::llround(us * 1e3))}; }

constexpr double to_seconds(Duration d) { return static_cast<double>(d.count()) * 1e-9; }
constexpr double to_milliseconds(Duration d) { return static_cast<double>(d.count()) * 1e-6; }
constexpr double to_microseconds(Duration d) { return static_cast<double>(d.count()) * 1e-3; }

}  // namespace timerig
