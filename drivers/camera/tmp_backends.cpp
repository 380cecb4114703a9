#include "drivers/camera/backends.hpp"
#include "core/errors.hpp"
namespace timerig::drivers::camera {
std::unique_ptr<FrameSource> make_v4l2_camera(const std::string&, const std::string&, int, const HostClock&) { throw DeviceError("x"); }
std::unique_ptr<FrameSource> make_aravis_camera(const std::string&, const std::string&, int, const HostClock&) { throw DeviceError("x"); }
std::unique_ptr<FrameSource> make_libcamera_camera(const std::string&, const std::string&, const HostClock&) { throw DeviceError("x"); }
}
