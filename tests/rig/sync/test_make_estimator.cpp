#include <catch2/catch.hpp>

#include "core/errors.hpp"
#include "rig/sync/make_estimator.hpp"

using namespace timerig;
using namespace timerig::rig;

TEST_CASE("the factory builds every known estimator kind under its own name") {
  for (const auto kind : kEstimatorKinds) {
    const auto estimator = make_clock_sync_estimator(kind);
    REQUIRE(estimator != nullptr);
    CHECK(estimator->name() == kind);
    CHECK(estimator->estimate(HostTime{}).empty);
  }
}

TEST_CASE("the factory rejects an unknown kind and names the known ones") {
  CHECK_THROWS_AS(make_clock_sync_estimator("kalman"), BadInput);
  CHECK_THROWS_WITH(make_clock_sync_estimator("kalman"), Catch::Contains("robust, lowpass, px4, min-rtt"));
}
