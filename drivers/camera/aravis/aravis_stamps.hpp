#pragma once
// Aravis stamps a buffer's arrival (its "system timestamp": the GigE leader packet's receipt)
// with g_get_real_time(), CLOCK_REALTIME; the canonical host clock is CLOCK_MONOTONIC. The offset
// between the two is read at conversion time, so an NTP step in between moves a stamp by it.

#include <glib.h>

#include <cstdint>
#include <optional>

#include "core/time/timestamp.hpp"

namespace timerig::drivers::camera {

/// An Aravis system timestamp (ns of CLOCK_REALTIME) on the canonical clock; none for 0 (unset).
inline std::optional<HostTime> aravis_system_stamp_to_host(std::uint64_t system_ns) {
  if (system_ns == 0) {
    return std::nullopt;
  }
  const std::int64_t realtime_minus_monotonic_ns = (g_get_real_time() - g_get_monotonic_time()) * 1000;
  return HostTime::from_ns(static_cast<std::int64_t>(system_ns) - realtime_minus_monotonic_ns);
}

}  // namespace timerig::drivers::camera
