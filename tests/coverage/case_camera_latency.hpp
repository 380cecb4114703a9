#pragma once
// camera-latency's coverage cases: the LED on a mock wire (its jitter independent per flash) and
// on a simulated rig's output (its timing error, the rig's clock sync, shared by every flash).

#include <cstdint>

#include "tests/coverage/coverage_tally.hpp"

namespace timerig::coverage {

void camera_latency_mock_led_case(std::uint64_t seed, Tally& tally);
void camera_latency_rig_led_case(std::uint64_t seed, Tally& tally);

}  // namespace timerig::coverage
