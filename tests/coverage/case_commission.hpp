#pragma once
// Commissioning's coverage cases: the response read by the optical tachometer, or by ESC telemetry
// alone with its delay declared in the airframe, taken from the calibration store (measured by an
// earlier tachometer commissioning of the same ESC model), or unknown.

#include <cstdint>

#include "tests/coverage/coverage_tally.hpp"

namespace timerig::coverage {

void commission_tachometer_case(std::uint64_t seed, Tally& tally);
void commission_telemetry_unknown_delay_case(std::uint64_t seed, Tally& tally);
void commission_telemetry_declared_delay_case(std::uint64_t seed, Tally& tally);
void commission_telemetry_stored_delay_case(std::uint64_t seed, Tally& tally);

}  // namespace timerig::coverage
