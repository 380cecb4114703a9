#pragma once
// One Aravis camera set up for triggered acquisition (FrameStart on a trigger source, trigger mode
// on), its stream and a pool of buffers. A camera that stops answering (Aravis' control-lost) makes
// the next pop or software trigger throw a lost-device error.

#include <memory>
#include <optional>
#include <string>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/camera/aravis/aravis_control_lost.hpp"
#include "procedures/trigger_sync/frame_matching.hpp"

typedef struct _ArvCamera ArvCamera;
typedef struct _ArvStream ArvStream;

namespace timerig::trigger_sync {

class TriggeredStream {
 public:
  /// `camera`: the bench's `camera:` section (device, exposure_us). `source`: "Software" or a
  /// GenICam trigger input such as "Line0".
  TriggeredStream(const config::DeviceConfig& camera, const std::string& source);
  ~TriggeredStream();
  TriggeredStream(const TriggeredStream&) = delete;
  TriggeredStream& operator=(const TriggeredStream&) = delete;

  void start();
  void stop();
  void software_trigger();
  /// Waits at most `timeout` for a frame, stamped with its receipt (Aravis' stamp of its leader
  /// packet; `runtime`'s clock where the buffer has none); a buffer that came back incomplete is
  /// recycled unseen.
  std::optional<TriggeredFrame> pop(Duration timeout, const Runtime& runtime);
  /// The Aravis camera, for what this class does not carry (a test's fake-camera signals).
  [[nodiscard]] ArvCamera* native() { return cam_.get(); }

 private:
  struct Unref {
    void operator()(void* object) const;
  };
  std::string device_id_;
  std::unique_ptr<ArvCamera, Unref> cam_;
  std::unique_ptr<ArvStream, Unref> stream_;
  std::unique_ptr<drivers::camera::AravisControlLostWatch> control_lost_;
  bool running_ = false;
};

}  // namespace timerig::trigger_sync
