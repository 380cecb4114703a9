#pragma once
// Recorded exchanges as `timerig sync --exchanges-csv` writes them: a header line
// `t1_ns,t2_ticks,t3_ticks,t4_ns`, then one exchange a line, t1/t4 in host nanoseconds and t2/t3 in
// rig timer ticks. Read back for replay (fixtures/traces/), the ticks turned into rig time at
// `timer_hz`.

#include <cstdint>
#include <string>
#include <vector>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

inline constexpr const char* kExchangesCsvHeader = "t1_ns,t2_ticks,t3_ticks,t4_ns";

/// Every exchange of the file, in its order. BadInput naming file and line on a malformed one.
std::vector<SyncExchange> read_exchanges_csv(const std::string& path, std::uint32_t timer_hz = 1000000);

}  // namespace timerig::rig
