#pragma once
// The camera capability's backends by name (camera_backends.cpp lists them, one line each) and the
// keys every `camera:` section takes, whatever its driver:
//
//   camera:
//     driver: mock | v4l2 | aravis | libcamera
//     model: acme-gs-640          the key of the per-model calibration (default: the device's own)
//     trigger: free_run | software | line | line0 | line1 | line2 | line3   (line = line0)
//     trigger_activation: rising_edge | falling_edge   (line triggers; default rising_edge)
//     exposure_us: 1000           set at open
//     fps: 30                     the free-running rate; under `software`, the rate a live adapter triggers at
//
// plus the driver's own: mock {mock: {...}}, v4l2 {device, buffers, subdevice}, aravis {device_id or
// device, buffers}, libcamera {camera_id}; the real ones also take the stream request
// (stream_request.hpp: pixel_format, width, height). A backend that has no trigger input refuses a
// trigger.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config/backend_registry.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/stream_request.hpp"
#include "drivers/device_context.hpp"

namespace timerig::drivers::camera {

/// What a backend offers beyond frames: a trigger input (line and/or software).
inline constexpr const char* kTriggerInputFeature = "trigger_input";

/// The settings every camera section carries.
struct CameraSettings {
  std::string model;
  std::optional<TriggerInput> trigger;  ///< none: free run
  bool free_run_asked = false;          ///< `trigger: free_run` said so (the camera is then told)
  std::optional<Duration> exposure;
  std::optional<double> fps;
  /// The stream the section asks for (format, size, rate, exposure): what a real backend opens with.
  StreamRequest stream;
};

/// Reads the keys every camera section takes; `default_model` when the section names none.
CameraSettings parse_camera_settings(const config::DeviceConfig& section, const std::string& default_model);
/// Those keys plus a backend's own, for ConfigNode::expect_keys.
std::vector<std::string> camera_section_keys(std::vector<std::string> backend_keys);
/// Sets an opened camera up as the section says (exposure, frame rate, trigger input).
void apply_camera_settings(FrameSource& camera, const CameraSettings& settings);
/// The trigger input alone, for a backend that opened with the stream request (exposure and rate).
void apply_trigger_settings(FrameSource& camera, const CameraSettings& settings);

using CameraRegistry = config::BackendRegistry<Opened<FrameSource>, DeviceContext>;
using CameraBackend = CameraRegistry::Entry;

/// Every camera backend (camera_backends.cpp).
const CameraRegistry& camera_registry();

}  // namespace timerig::drivers::camera
