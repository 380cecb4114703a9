#pragma once
// The camera backends' registry entries (each defined in its own folder, listed once in
// camera_backends.cpp) and the constructors of the real ones, so that neither the list nor a test
// needs a backend's own header.

#include <memory>
#include <string>

#include "core/time/clock.hpp"
#include "drivers/camera/aravis/aravis_options.hpp"
#include "drivers/camera/camera_registry.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/libcamera/libcamera_options.hpp"
#include "drivers/camera/v4l2/v4l2_options.hpp"

namespace timerig::drivers::camera {

CameraBackend mock_camera_backend();
CameraBackend v4l2_camera_backend();
CameraBackend aravis_camera_backend();
CameraBackend libcamera_camera_backend();

/// V4L2 mmap streaming, configured as the bench asks (v4l2_options.hpp).
std::unique_ptr<FrameSource> make_v4l2_camera(const V4l2Options& options, const HostClock& clock);
/// Aravis (GigE Vision / USB3 Vision / Fake), configured as the bench asks (aravis_options.hpp).
std::unique_ptr<FrameSource> make_aravis_camera(const AravisOptions& options, const HostClock& clock);
/// libcamera, configured as the bench asks (libcamera_options.hpp).
std::unique_ptr<FrameSource> make_libcamera_camera(const LibcameraOptions& options, const HostClock& clock);

}  // namespace timerig::drivers::camera
