#include "drivers/camera/aravis/aravis_control_lost.hpp"

#include <arv.h>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::drivers::camera {

namespace {
void on_control_lost(ArvDevice* /*device*/, gpointer flag) { static_cast<std::atomic<bool>*>(flag)->store(true); }
}  // namespace

AravisControlLostWatch::AravisControlLostWatch(ArvDevice* device, std::string device_id)
    : device_(device), device_id_(std::move(device_id)) {
  handler_ = g_signal_connect(device_, "control-lost", G_CALLBACK(on_control_lost), &lost_);
}

AravisControlLostWatch::~AravisControlLostWatch() {
  if (handler_ != 0) {
    g_signal_handler_disconnect(device_, handler_);
  }
}

void AravisControlLostWatch::throw_if_lost() const {
  if (lost()) {
    throw DeviceError(fmt::format("aravis: {}: the camera stopped answering (unplugged or powered off)", device_id_),
                      /*lost=*/true);
  }
}

}  // namespace timerig::drivers::camera
