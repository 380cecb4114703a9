#pragma once
// Aravis reports failures through GError out-parameters; the drivers turn a set one into a
// DeviceError naming what was being done.

#include <glib.h>

#include <string>
#include <string_view>

#include "core/errors.hpp"

namespace timerig::drivers::camera {

/// Throws DeviceError("aravis: <what>: <message>") for a set `error`, freeing it.
inline void throw_if_aravis_error(GError* error, std::string_view what) {
  if (error != nullptr) {
    std::string message = "aravis: ";
    message.append(what).append(": ").append(error->message);
    g_error_free(error);
    throw DeviceError(message);
  }
}

}  // namespace timerig::drivers::camera
