// Live tests of the real camera backends, one ctest entry each: they stream from a camera when
// the machine has one and report "skipped" (exit 77) with the reason when it does not.
//   live_camera_test libcamera | v4l2 [/dev/videoN]

#include <sys/stat.h>

#include <cstdio>
#include <string>

#include "core/errors.hpp"
#include "core/time/clock.hpp"
#include "drivers/camera/backends.hpp"
#include "drivers/camera/libcamera_camera.hpp"

using namespace timerig;
using namespace timerig::drivers::camera;

namespace {
constexpr int kSkipped = 77;

int stream_and_check(FrameSource& cam, const HostClock& clock) {
  cam.start();
  std::vector<Frame> frames;
  const HostTime deadline = clock.now() + seconds(10);
  while (frames.size() < 30 && clock.now() < deadline) {
    cam.pump(milliseconds(100));
    for (auto& f : cam.take_frames()) {
      f.owner.reset();
      frames.push_back(std::move(f));
    }
  }
  cam.stop();
  if (frames.size() < 30) {
    std::printf("FAIL: %zu frames in 10 s\n", frames.size());
    return 1;
  }
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (frames[i].id <= frames[i - 1].id || !frames[i].driver_stamp ||
        *frames[i].driver_stamp <= *frames[i - 1].driver_stamp || *frames[i].driver_stamp > frames[i].arrival) {
      std::printf("FAIL: frame %zu: ids or stamps out of order\n", i);
      return 1;
    }
  }
  std::printf("ok: %zu frames, stamps '%s'\n", frames.size(), to_string(frames.back().stamp_meaning).c_str());
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string backend = argc > 1 ? argv[1] : "";
  MonotonicHostClock clock;
  try {
    if (backend == "libcamera") {
      if (LibcameraCamera::cameras_present() == 0) {
        std::printf(
            "skipped: libcamera lists no camera on this machine (no pipeline handler matched a kernel device)\n");
        return kSkipped;
      }
      auto cam = make_libcamera_camera(LibcameraOptions{}, clock);
      return stream_and_check(*cam, clock);
    }
    if (backend == "v4l2") {
      const std::string device = argc > 2 ? argv[2] : "/dev/video0";
      struct stat st {};
      if (stat(device.c_str(), &st) != 0) {
        std::printf("skipped: no V4L2 device at %s\n", device.c_str());
        return kSkipped;
      }
      V4l2Options options;
      options.device = device;
      auto cam = make_v4l2_camera(options, clock);
      return stream_and_check(*cam, clock);
    }
  } catch (const DeviceError& e) {
    std::printf("FAIL: %s\n", e.what());
    return 1;
  }
  std::printf("usage: live_camera_test libcamera | v4l2 [/dev/videoN]\n");
  return 2;
}
