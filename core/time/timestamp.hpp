#pragma once
// A point in time in one clock domain, in integer nanoseconds since that clock's own epoch.

#include <compare>
#include <cstdint>

#include "core/time/clock_domain.hpp"
#include "core/time/duration.hpp"

namespace timerig {

template <class Domain>
class Timestamp {
 public:
  using domain_type = Domain;

  constexpr Timestamp() = default;
  static constexpr Timestamp from_ns(std::int64_t ns) { return Timestamp{Duration{ns}}; }
  static constexpr Timestamp from_epoch(Duration since_epoch) { return Timestamp{since_epoch}; }

  [[nodiscard]] constexpr std::int64_t ns() const { return since_epoch_.count(); }
  [[nodiscard]] constexpr Duration since_epoch() const { return since_epoch_; }
  [[nodiscard]] constexpr double seconds() const { return to_seconds(since_epoch_); }

  constexpr Timestamp& operator+=(Duration d) {
    since_epoch_ += d;
    return *this;
  }
  constexpr Timestamp& operator-=(Duration d) {
    since_epoch_ -= d;
    return *this;
  }
  friend constexpr Timestamp operator+(Timestamp t, Duration d) { return t += d; }
  friend constexpr Timestamp operator+(Duration d, Timestamp t) { return t += d; }
  friend constexpr Timestamp operator-(Timestamp t, Duration d) { return t -= d; }
  // Only stamps of the same domain subtract to a duration or compare; there is deliberately no
  // template over two domains here.
  friend constexpr Duration operator-(Timestamp a, Timestamp b) { return a.since_epoch_ - b.since_epoch_; }
  friend constexpr auto operator<=>(Timestamp a, Timestamp b) = default;

 private:
  constexpr explicit Timestamp(Duration since_epoch) : since_epoch_(since_epoch) {}
  Duration since_epoch_{0};
};

using HostTime = Timestamp<domain::Host>;
using RigTime = Timestamp<domain::Rig>;
using CameraTime = Timestamp<domain::Camera>;
using GpsTime = Timestamp<domain::Gps>;
using SimTime = Timestamp<domain::Sim>;

/// True when `a - b` is a valid expression: used to prove cross-domain arithmetic is rejected.
template <class A, class B>
concept Subtractable = requires(A a, B b) {
  a - b;
};
template <class A, class B>
concept Comparable = requires(A a, B b) {
  a < b;
};

static_assert(Subtractable<HostTime, HostTime>);
static_assert(!Subtractable<HostTime, RigTime>, "stamps of two clock domains must not subtract");
static_assert(!Comparable<HostTime, CameraTime>, "stamps of two clock domains must not compare");

}  // namespace timerig
