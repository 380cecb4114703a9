// Live tests of the real camera backends, one ctest entry each: they stream from a camera when
// the machine has one (three streams, and a frame read after its camera closed) and report
// "skipped" (exit 77) with the reason when it does not.
//   live_camera_test libcamera | v4l2 [/dev/videoN]

#include <sys/stat.h>

#include <cstdio>
#include <string>

#include "core/errors.hpp"
#include "core/time/clock.hpp"
#include "drivers/camera/backends.hpp"
#include "drivers/camera/intensity_reader.hpp"
#include "drivers/camera/libcamera/libcamera_camera.hpp"

using namespace timerig;
using namespace timerig::drivers::camera;

namespace {
constexpr int kSkipped = 77;

/// One stream of 30 frames; the first is kept, pixels and all, in `keep` when given.
int stream_and_check(FrameSource& cam, const HostClock& clock, Frame* keep) {
  cam.start();
  std::vector<Frame> frames;
  const HostTime deadline = clock.now() + seconds(10);
  while (frames.size() < 30 && clock.now() < deadline) {
    cam.pump(milliseconds(100));
    for (auto& f : cam.take_frames()) {
      if (keep != nullptr && frames.empty()) {
        *keep = f;
      }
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

/// Three streams (two restarts), then a frame of the first read after the camera is gone.
int exercise(std::unique_ptr<FrameSource> cam, const HostClock& clock) {
  Frame kept;
  for (int stream = 0; stream < 3; ++stream) {
    if (const int failed = stream_and_check(*cam, clock, stream == 0 ? &kept : nullptr)) {
      return failed;
    }
  }
  cam.reset();
  try {
    IntensityReader reader;
    const cv::Mat image = reader.image(kept);
    std::printf("ok: a frame read after its camera closed: mean %.1f DN\n", cv::mean(image)[0]);
  } catch (const FrameDataError& e) {
    std::printf("FAIL: the kept frame: %s\n", e.what());
    return 1;
  }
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
            "skipped: libcamera lists no camera on this machine: libcamera 0.0.3 finds cameras only through "
            "media-controller devices (/dev/mediaN) that a kernel driver registers, and ships no virtual "
            "pipeline handler to stand in for one\n");
        return kSkipped;
      }
      return exercise(make_libcamera_camera(LibcameraOptions{}, clock), clock);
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
      return exercise(make_v4l2_camera(options, clock), clock);
    }
  } catch (const DeviceError& e) {
    std::printf("FAIL: %s\n", e.what());
    return 1;
  }
  std::printf("usage: live_camera_test libcamera | v4l2 [/dev/videoN]\n");
  return 2;
}
