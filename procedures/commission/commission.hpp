#pragma once
// `timerig commission`: per motor of an airframe, a series of throttle steps up and down at
// several operating points over DroneCAN, the first-order-plus-dead-time fit of each motor's
// response (from the optical tachometer when the airframe has one, and from ESC telemetry), and
// one record for the airframe with per-unit tau_up, tau_down and dead time.
//
// Safety first: nothing spins without confirmation; every level is inside the airframe's throttle
// limits; while a motor runs, telemetry silence longer than `telemetry_timeout_ms`, a current over
// `max_current_a`, an ESC that does not follow its commands, or a stop request (Ctrl-C) commands
// zero throttle at once. A fault ends that motor's run (the record says what happened and why) and
// the others still run; a stop request ends the whole session.

#include <string>

#include "core/config/airframe.hpp"
#include "core/record/record.hpp"
#include "procedures/session.hpp"

namespace timerig::commission {

inline constexpr const char* kProcedureName = "commission";
inline constexpr const char* kProcedureVersion = "1.0";

/// Runs the commissioning of `airframe` on the session's CAN bus. The caller has obtained the
/// operator's confirmation. Bad input (a motor without a `mock:` block on a simulated bus, a
/// CAN section with unknown keys) raises BadInput/ConfigError before any motor turns.
record::Record run_commission(Session& session, const config::Airframe& airframe);

}  // namespace timerig::commission
