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

#include <memory>
#include <string>
#include <vector>

#include "calibration/store.hpp"
#include "core/config/airframe.hpp"
#include "core/record/record.hpp"
#include "drivers/can/can_bus.hpp"
#include "drivers/edges/edge.hpp"
#include "rig/host/rig_device.hpp"
#include "session/session.hpp"

namespace timerig::procedures::commission {

inline constexpr const char* kProcedureName = "commission";
inline constexpr const char* kProcedureVersion = "1.0";

/// The session's devices as commissioning uses them: the bus, and each motor's tachometer edge
/// input (null without one).
struct CommissionHardware {
  /// The rig whose inputs capture the tachometer edges (benches with a `rig:`), kept in sync for
  /// the whole run; null without one.
  rig::host::RigDevice* rig = nullptr;
  can::CanBus* bus = nullptr;
  std::vector<std::unique_ptr<drivers::HostEdgeSource>> tachos;
  std::vector<int> blades;
  std::uint8_t local_node_id = 127;
  std::string rpm_source = "esc_telemetry";
  /// Who stamped the tachometer edges: "rig" (the rig's input capture, through its clock sync) or
  /// "mock_line" (a simulated capture on the canonical clock, for benches without a rig).
  std::string tacho_capture;
};

/// Opens the session's `can:` bus with the airframe on it (on a simulated bench, one simulated ESC
/// per motor from its `mock:` block). The airframe's `tacho: {first_channel: N}` puts motor k's
/// photodiode on rig input N + k: on a bench with a `rig:` the rig is opened, synced, and its
/// inputs N..N+k capture the edges; a simulated bench without one captures them on the canonical
/// clock directly. Bad input raises ConfigError/BadInput before any motor turns.
CommissionHardware open_hardware(Session& session, const config::Airframe& airframe);

/// Runs the commissioning of `airframe`. The caller has obtained the operator's confirmation.
/// With a `store`, a motor without a tachometer or a declared telemetry delay takes its ESC
/// model's delay from the store's latest commissioning with a tachometer.
record::Record run(Session& session, const config::Airframe& airframe, CommissionHardware& hw,
                   calibration::Store* store = nullptr);
record::Record run(Session& session, const config::Airframe& airframe, calibration::Store* store = nullptr);

/// Adds `results.moved_since_last` (units whose values moved past the store's drift tolerance since
/// their last commissioning), then imports the record's per-unit values. Returns what was imported.
calibration::ImportResult store_results(calibration::Store& store, record::Record& record);

}  // namespace timerig::procedures::commission
