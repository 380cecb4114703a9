#include <catch2/catch.hpp>

#include "core/time/stamped_sample.hpp"
#include "core/time/timestamp.hpp"

using namespace timerig;

TEST_CASE("timestamps of one domain subtract to integer nanoseconds") {
  const HostTime a = HostTime::from_ns(1'000'000'123);
  const HostTime b = a + milliseconds(250) + nanoseconds(7);
  CHECK((b - a).count() == 250'000'007);
  CHECK(b > a);
  CHECK((b - milliseconds(250)) - a == nanoseconds(7));
  CHECK(to_microseconds(b - a) == Approx(250000.007));
}

TEST_CASE("cross-domain arithmetic is rejected at compile time") {
  STATIC_REQUIRE(Subtractable<RigTime, RigTime>);
  STATIC_REQUIRE_FALSE(Subtractable<RigTime, HostTime>);
  STATIC_REQUIRE_FALSE(Subtractable<CameraTime, GpsTime>);
  STATIC_REQUIRE_FALSE(Comparable<SimTime, HostTime>);
}

TEST_CASE("duration helpers round to the nearest nanosecond") {
  CHECK(from_seconds(1.5e-9).count() == 2);
  CHECK(from_milliseconds(12.5) == microseconds(12500));
  CHECK(from_microseconds(-3.4).count() == -3400);
  CHECK(to_seconds(seconds(600)) == 600.0);
}

TEST_CASE("a stamped sample carries source, canonical, measure and publish stamps") {
  StampedSample<double, domain::Camera> s;
  s.value = 1.0;
  s.source = CameraTime::from_ns(5);
  s.canonical = HostTime::from_ns(100);
  s.measure = HostTime::from_ns(100);
  s.publish = HostTime::from_ns(100) + milliseconds(80);
  CHECK(s.age_at_publish() == milliseconds(80));
}
