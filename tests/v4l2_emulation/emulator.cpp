// The emulation's dispatch: which file descriptors belong to emulated devices, and the devices
// themselves. The configuration is read when a process first opens a path while
// $TIMERIG_V4L2_EMULATION names a file (and again when it names another one), so a test can set
// up one emulated bench after another in one process. Nothing here runs for a process that never
// sets the variable: every call goes straight on to the C library.

#include <fcntl.h>
#include <sys/eventfd.h>
#include <sys/mman.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "tests/v4l2_emulation/emulated_video_device.hpp"
#include "tests/v4l2_emulation/emulation_config.hpp"
#include "tests/v4l2_emulation/emulator_api.h"
#include "tests/v4l2_emulation/host_time_rig.hpp"
#include "tests/v4l2_emulation/led_timeline.hpp"

namespace timerig::test::v4l2_emulation {
namespace {

/// One emulated bench: its configuration, the sensor both nodes share, the LED and the rig.
struct Bench {
  std::string file;
  EmulationConfig config;
  std::shared_ptr<SensorState> sensor = std::make_shared<SensorState>();
  LedTimeline led;
  std::unique_ptr<HostTimeRig> rig;
};

struct Emulation {
  std::mutex mutex;
  std::list<Bench> benches;  // kept for the life of the process: their devices refer to them
  std::map<int, std::unique_ptr<EmulatedVideoDevice>> videos;
  std::map<int, std::unique_ptr<EmulatedSubdevice>> subdevices;
  std::map<int, HostTimeRig*> serial_ports;  // the host's end of each emulated rig's terminal
};

Emulation& emulation() {
  static Emulation* e = new Emulation;  // never destroyed: devices may be closed during exit
  return *e;
}

std::atomic<int> g_open_devices{0};
std::atomic<int> g_open_serial_ports{0};
thread_local bool g_inside = false;  // the emulation's own file accesses pass straight through

/// The bench $TIMERIG_V4L2_EMULATION names, loaded on first use; nullptr without the variable.
Bench* current_bench(Emulation& e) {
  const char* file = std::getenv("TIMERIG_V4L2_EMULATION");
  if (file == nullptr || *file == '\0') {
    return nullptr;
  }
  if (e.benches.empty() || e.benches.back().file != file) {
    Bench& bench = e.benches.emplace_back();
    bench.file = file;
    try {
      bench.config = load_emulation_config(file);
    } catch (const std::exception& err) {
      std::fprintf(stderr, "timerig v4l2 emulation: %s\n", err.what());
      std::abort();  // a broken emulation file is a broken test, not a device to report on
    }
    bench.sensor->params = bench.config.sensor;
  }
  return &e.benches.back();
}

/// The emulation's own guard for calls it makes to the C library while handling one.
struct Inside {
  Inside() { g_inside = true; }
  ~Inside() { g_inside = false; }
  Inside(const Inside&) = delete;
  Inside& operator=(const Inside&) = delete;
};

}  // namespace
}  // namespace timerig::test::v4l2_emulation

using namespace timerig::test::v4l2_emulation;

extern "C" int timerig_emulation_open(const char* path, int flags, int* handled) {
  *handled = 0;
  if (g_inside || std::getenv("TIMERIG_V4L2_EMULATION") == nullptr) {
    return -1;
  }
  const Inside inside;
  Emulation& e = emulation();
  std::lock_guard lock(e.mutex);
  Bench* bench = current_bench(e);
  if (bench == nullptr) {
    return -1;
  }
  const std::string p = path;
  const EmulationConfig& c = bench->config;
  if (p == c.video || (!c.subdevice.empty() && p == c.subdevice)) {
    *handled = 1;
    // The node's descriptor: an eventfd, readable while a buffer is done.
    const int fd = eventfd(0, EFD_NONBLOCK | ((flags & O_CLOEXEC) != 0 ? EFD_CLOEXEC : 0));
    if (fd < 0) {
      return -1;
    }
    if (p == c.video) {
      e.videos[fd] =
          std::make_unique<EmulatedVideoDevice>(c, bench->sensor, c.serial.empty() ? nullptr : &bench->led, fd);
    } else {
      e.subdevices[fd] = std::make_unique<EmulatedSubdevice>(bench->sensor);
    }
    ++g_open_devices;
    return fd;
  }
  if (!c.serial.empty() && p == c.serial) {
    *handled = 1;
    if (!bench->rig) {
      bench->rig = std::make_unique<HostTimeRig>(c.rig, bench->led);
    }
    const int fd = timerig_emulation_real_open(bench->rig->terminal().c_str(), flags, 0);
    if (fd >= 0) {
      e.serial_ports[fd] = bench->rig.get();
      ++g_open_serial_ports;
    }
    return fd;
  }
  return -1;
}

extern "C" int timerig_emulation_ioctl(int fd, unsigned long request, void* arg, int* handled) {
  *handled = 0;
  if (g_open_devices.load() == 0 || g_inside) {
    return -1;
  }
  Emulation& e = emulation();
  EmulatedVideoDevice* video = nullptr;
  EmulatedSubdevice* subdevice = nullptr;
  {
    std::lock_guard lock(e.mutex);
    if (const auto it = e.videos.find(fd); it != e.videos.end()) {
      video = it->second.get();
    } else if (const auto sub = e.subdevices.find(fd); sub != e.subdevices.end()) {
      subdevice = sub->second.get();
    }
  }
  if (video == nullptr && subdevice == nullptr) {
    return -1;
  }
  *handled = 1;
  const Inside inside;
  return video != nullptr ? video->ioctl(request, arg) : subdevice->ioctl(request, arg);
}

extern "C" void* timerig_emulation_mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset,
                                        int* handled) {
  *handled = 0;
  if (g_open_devices.load() == 0 || g_inside || fd < 0) {
    return MAP_FAILED;
  }
  Emulation& e = emulation();
  EmulatedVideoDevice* video = nullptr;
  {
    std::lock_guard lock(e.mutex);
    if (const auto it = e.videos.find(fd); it != e.videos.end()) {
      video = it->second.get();
    }
  }
  if (video == nullptr) {
    return MAP_FAILED;
  }
  *handled = 1;
  const Inside inside;
  return video->mmap(addr, length, prot, flags, offset);
}

extern "C" ssize_t timerig_emulation_write(int fd, const void* data, size_t length, int* handled) {
  *handled = 0;
  if (g_open_serial_ports.load() == 0 || g_inside) {
    return -1;
  }
  const std::int64_t at_ns = [] {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
  }();
  Emulation& e = emulation();
  std::lock_guard lock(e.mutex);
  const auto it = e.serial_ports.find(fd);
  if (it == e.serial_ports.end()) {
    return -1;
  }
  *handled = 1;
  const Inside inside;
  it->second->receive(static_cast<const std::uint8_t*>(data), length, at_ns);
  return static_cast<ssize_t>(length);
}

extern "C" int timerig_emulation_close(int fd, int* handled) {
  *handled = 0;
  if (g_inside || (g_open_serial_ports.load() == 0 && g_open_devices.load() == 0)) {
    return 0;
  }
  Emulation& e = emulation();
  if (g_open_serial_ports.load() > 0) {
    std::lock_guard lock(e.mutex);
    if (e.serial_ports.erase(fd) > 0) {
      --g_open_serial_ports;
    }
  }
  if (g_open_devices.load() == 0) {
    return 0;
  }
  std::unique_ptr<EmulatedVideoDevice> video;
  std::unique_ptr<EmulatedSubdevice> subdevice;
  {
    std::lock_guard lock(e.mutex);
    if (const auto it = e.videos.find(fd); it != e.videos.end()) {
      video = std::move(it->second);
      e.videos.erase(it);
    } else if (const auto sub = e.subdevices.find(fd); sub != e.subdevices.end()) {
      subdevice = std::move(sub->second);
      e.subdevices.erase(sub);
    }
  }
  if (!video && !subdevice) {
    return 0;
  }
  *handled = 1;
  --g_open_devices;
  const Inside inside;
  video.reset();  // stops streaming, writes the truth
  return 0;
}
