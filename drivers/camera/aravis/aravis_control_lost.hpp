#pragma once
// Watches an Aravis device for "control-lost": what Aravis' heartbeat thread emits when a camera
// stops answering (a GigE camera unplugged or powered off). Without it a stream just stops
// delivering and a procedure waits out its run; with it the next check throws a lost-device error,
// so the procedure ends with a partial record of what came before.

#include <atomic>
#include <string>

typedef struct _ArvDevice ArvDevice;

namespace timerig::drivers::camera {

class AravisControlLostWatch {
 public:
  /// `device_id` names the camera in the error. The device must outlive the watch.
  AravisControlLostWatch(ArvDevice* device, std::string device_id);
  ~AravisControlLostWatch();
  AravisControlLostWatch(const AravisControlLostWatch&) = delete;
  AravisControlLostWatch& operator=(const AravisControlLostWatch&) = delete;

  [[nodiscard]] bool lost() const { return lost_.load(); }
  /// Throws DeviceError(lost) once the camera stopped answering.
  void throw_if_lost() const;

 private:
  ArvDevice* device_;
  std::string device_id_;
  // Set from Aravis' heartbeat thread.
  std::atomic<bool> lost_{false};
  unsigned long handler_ = 0;
};

}  // namespace timerig::drivers::camera
