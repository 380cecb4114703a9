#pragma once
// Constructors of the real camera backends, so the factory does not pull in their headers.

#include <memory>
#include <string>

#include "core/time/clock.hpp"
#include "drivers/camera/frame_source.hpp"

namespace timerig::drivers::camera {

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
