#pragma once
// trigger-sync's coverage case: the camera clock's offset and drift and the trigger delay.

#include <cstdint>

#include "tests/coverage/coverage_tally.hpp"

namespace timerig::coverage {

void trigger_sync_case(std::uint64_t seed, Tally& tally);

}  // namespace timerig::coverage
