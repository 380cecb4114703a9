#pragma once
// Everything a procedure needs from its surroundings, built once from the CLI's options: the bench,
// the runtime (the simulated world for a mocked bench, the host's clock otherwise), the seed, the
// output folder, the provenance every record starts from, and the bench's devices.
//
// Every device section is checked when the session starts (each backend's parse step, so a bad key
// fails before anything runs) and opened the first time a procedure asks for it, once: one rig and
// its clock sync serve the LED, the trigger, the PPS capture and the tachometer alike. The session
// owns the devices and their I/O pumps; a procedure sees each device through its capability's
// interface only, whichever backend the bench names.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config/bench.hpp"
#include "core/record/record.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/camera/camera_registry.hpp"
#include "drivers/can/can_bus_registry.hpp"
#include "drivers/device_context.hpp"
#include "drivers/edges/edge_input_registry.hpp"
#include "drivers/output/pulse_output_registry.hpp"
#include "drivers/pipeline/message_pipeline.hpp"
#include "rig/host/rig_device.hpp"

namespace timerig {

struct SessionOptions {
  std::string bench_path;
  std::string out_dir = "out";
  std::optional<std::uint64_t> seed;
  std::string conditions = "cold";
  bool verbose = false;
  bool quiet = false;
};

/// How a procedure wants the bench's rig: which estimator judges its exchanges, and how its
/// clock sync runs for the devices on its channels.
struct RigUse {
  std::string estimator = "robust";
  rig::host::SyncStart sync;
};

class Session final : public drivers::DeviceContext {
 public:
  explicit Session(SessionOptions options);
  ~Session() override;
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  [[nodiscard]] const config::Bench& bench() const { return bench_; }
  [[nodiscard]] Runtime& runtime() override { return *runtime_; }
  /// The simulated world, or nullptr on a bench with real devices.
  [[nodiscard]] sim::SimWorld* world() { return world_.get(); }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }
  [[nodiscard]] const SessionOptions& options() const { return options_; }
  [[nodiscard]] const std::string& out_dir() const { return options_.out_dir; }
  /// Draw progress bars (stderr is a terminal and not --quiet).
  [[nodiscard]] bool interactive() const;
  [[nodiscard]] bool quiet() const { return options_.quiet; }
  /// Provenance for a new record: bench, backends, conditions, seed, software version.
  [[nodiscard]] record::Provenance provenance() const;
  /// Seconds since the session's start on its canonical clock, for phase timing.
  [[nodiscard]] double elapsed_s() const;
  /// Ends a record: its start and end times, and the reason `interrupted` when the run was asked
  /// to stop (a signal, a watchdog) before it was done.
  void finish(record::Record& record, const std::string& started_utc);

  // --- the bench's devices, each opened on first use; BadInput when the bench lacks the section ---
  [[nodiscard]] drivers::camera::FrameSource& camera();
  [[nodiscard]] const drivers::camera::CameraSettings& camera_settings() const;
  /// The camera backends that have a trigger input, for a procedure that needs one.
  [[nodiscard]] static std::vector<std::string> cameras_with_trigger_input();
  /// Whether the bench has a message pipeline: a simulated bench always does, a real one with a camera.
  [[nodiscard]] bool has_pipeline() const;
  /// The messages the bench publishes, for pipeline-latency and monitor: the simulated pipeline on
  /// a simulated bench (`procedures.pipeline_latency`, else `camera.mock.pipeline`), the bench
  /// camera's frames on a real one.
  [[nodiscard]] drivers::pipeline::MessagePipeline& pipeline();
  [[nodiscard]] drivers::PulseOutput& led();
  [[nodiscard]] drivers::PulseOutput& trigger();
  /// The host's PPS input (its edges, and its receiver's quantization reports where it sends them).
  [[nodiscard]] drivers::EdgeInput& pps();
  /// The rig input the PPS wire also goes to (`pps.rig_channel`), or -1.
  [[nodiscard]] int pps_rig_channel() const;
  /// The CAN bus; on a simulated bench it carries the simulated ESCs of the airframe set before.
  [[nodiscard]] can::CanBus& can();
  [[nodiscard]] const can::CanSettings& can_settings() const;
  /// The airframe on the bench, before the CAN bus is opened (its simulated ESCs model it); the
  /// bus is opened once, so another airframe after that is a logic error.
  void set_airframe(const config::Airframe& airframe);
  [[nodiscard]] const config::Airframe* airframe() const override { return airframe_; }

  /// How the rig is to be used; before it is first opened.
  void use_rig(RigUse use);
  /// The bench's rig, opened and greeted (its clock sync not started).
  [[nodiscard]] rig::host::RigDevice& rig();
  /// The rig if this session opened it (for a record's provenance), else null.
  [[nodiscard]] rig::host::RigDevice* opened_rig() { return rig_.get(); }
  /// The bench's rig with its clock sync running and converged (RigUse::sync).
  [[nodiscard]] rig::host::RigDevice& synced_rig();
  [[nodiscard]] drivers::RigChannels& rig_channels() override { return synced_rig(); }
  /// The edges rig input `channel` captures, in the rig's clock (and canonical through its sync).
  [[nodiscard]] std::unique_ptr<drivers::RigEdgeSource> rig_capture(int channel);
  /// The rising edges on rig input `channel` on the canonical clock: the rig's capture through its
  /// synced clock on a bench with a rig, a simulated capture of the wire on a rig-less simulated
  /// bench; `capture` says which ("rig", "mock_line").
  [[nodiscard]] std::unique_ptr<drivers::HostEdgeSource> input_edges(int channel, std::string& capture);

  /// Checks every device section of `bench` (each backend's parse step), opening nothing.
  static void check_devices(const config::Bench& bench);

 private:
  struct Parsed;

  SessionOptions options_;
  config::Bench bench_;
  std::uint64_t seed_;
  std::unique_ptr<sim::SimWorld> world_;
  std::unique_ptr<Runtime> runtime_;
  HostTime started_;
  std::unique_ptr<Parsed> parsed_;
  RigUse rig_use_;
  const config::Airframe* airframe_ = nullptr;
  // Devices, in the order they go: everything on the rig before the rig.
  std::unique_ptr<rig::host::RigDevice> rig_;
  std::optional<drivers::Opened<drivers::PulseOutput>> led_;
  std::optional<drivers::Opened<drivers::PulseOutput>> trigger_;
  std::optional<drivers::Opened<drivers::EdgeInput>> pps_;
  std::optional<drivers::Opened<can::CanBus>> can_;
  std::optional<drivers::Opened<drivers::camera::FrameSource>> camera_;
  Runtime::PumpRegistration camera_pump_;
  std::unique_ptr<drivers::pipeline::MessagePipeline> pipeline_;
};

/// The conditions a procedure may run under.
bool is_valid_condition(const std::string& c);

}  // namespace timerig
