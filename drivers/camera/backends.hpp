#pragma once
// The camera backends' registry entries (each defined in its own folder, listed once in
// camera_backends.cpp) and the constructors of the real ones, so that neither the list nor a test
// needs a backend's own header.

#include <memory>
#include <string>

#include "core/time/clock.hpp"
#include "drivers/camera/camera_registry.hpp"
#include "drivers/camera/frame_source.hpp"

namespace timerig::drivers::camera {

CameraBackend mock_camera_backend();
CameraBackend v4l2_camera_backend();
CameraBackend aravis_camera_backend();
CameraBackend libcamera_camera_backend();

/// V4L2 mmap streaming on `device` with `buffers` kernel buffers.
std::unique_ptr<FrameSource> make_v4l2_camera(const std::string& device, const std::string& model, int buffers,
                                              const HostClock& clock);
/// Aravis (GigE Vision / USB3 Vision / Fake); an empty id opens the first camera found.
std::unique_ptr<FrameSource> make_aravis_camera(const std::string& device_id, const std::string& model, int buffers,
                                                const HostClock& clock);
/// libcamera; an empty id opens the first camera the manager lists.
std::unique_ptr<FrameSource> make_libcamera_camera(const std::string& camera_id, const std::string& model,
                                                   const HostClock& clock);

}  // namespace timerig::drivers::camera
