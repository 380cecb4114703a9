#include <catch2/catch.hpp>

#include "core/time/clock_model.hpp"

using namespace timerig;

TEST_CASE("a clock model converts with offset and rate, anchored at its reference") {
  // rig = 12.5 s + (1 + 20 ppm) * host, anchored at host 1000 s.
  const HostTime ref = HostTime::from_epoch(seconds(1000));
  const RigTime rig_ref = RigTime::from_epoch(seconds(1000) + from_seconds(12.5) + microseconds(20000));
  const ClockModel<domain::Host, domain::Rig> m(ref, rig_ref, 20e-6, microseconds(3), 0.1e-6);

  CHECK(m.convert(ref) == rig_ref);
  // 60 s later the rig has gained 1.2 ms more.
  const RigTime later = m.convert(ref + seconds(60));
  CHECK((later - rig_ref) == seconds(60) + microseconds(1200));
  CHECK(m.rate_ppm() == Approx(20.0));
  CHECK(m.offset_at(ref).count() == (from_seconds(12.5) + microseconds(20000)).count());
}

TEST_CASE("inverting a clock model round-trips to the nanosecond") {
  const ClockModel<domain::Host, domain::Camera> m(HostTime::from_ns(5'000'000'000), CameraTime::from_ns(123), -35e-6);
  for (std::int64_t s : {0, 1, 59, 3600, 86400}) {
    const HostTime h = HostTime::from_ns(5'000'000'000) + seconds(s);
    CHECK(std::llabs((m.invert(m.convert(h)) - h).count()) <= 1);
  }
  const auto inv = m.inverse();
  const CameraTime c = CameraTime::from_ns(123) + seconds(100);
  CHECK(std::llabs((inv.convert(c) - m.invert(c)).count()) <= 1);
}

TEST_CASE("a clock model's uncertainty grows with distance from its anchor") {
  const ClockModel<domain::Host, domain::Rig> m(HostTime{}, RigTime{}, 0.0, microseconds(10), 1e-6);
  CHECK(m.uncertainty_at(HostTime{}) == microseconds(10));
  // 1 ppm over 100 s is 100 µs, combined in quadrature with the 10 µs at the anchor.
  CHECK(to_microseconds(m.uncertainty_at(HostTime{} + seconds(100))) ==
        Approx(std::sqrt(100.0 + 10000.0)).epsilon(1e-5));
}
