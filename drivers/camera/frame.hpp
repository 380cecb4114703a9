#pragma once
// One frame as a FrameSource delivers it: pixels (zero-copy where the backend allows: the frame
// keeps the backend's buffer alive and hands it back when the last copy of the frame goes away),
// and every stamp the stack offers, each in its own clock domain with its meaning spelled out.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/time/timestamp.hpp"
#include "drivers/camera/pixel_format.hpp"

namespace timerig::drivers::camera {

/// What instant a driver/kernel stamp marks. The LED procedure measures the offset from this stamp
/// to the frame's true exposure midpoint, so the meaning is only a hint for humans and sanity checks.
enum class StampMeaning {
  start_of_exposure,  ///< V4L2_BUF_FLAG_TSTAMP_SRC_SOE; a mock camera with `stamp: start_of_exposure`
  end_of_readout,     ///< end of the last row's exposure; a mock camera with `stamp: end_of_readout`
  end_of_frame,       ///< V4L2_BUF_FLAG_TSTAMP_SRC_EOF: last pixel received by the driver
  buffer_dequeued,    ///< stamped by us when the buffer left the driver (no kernel stamp available)
  unknown,
};

std::string to_string(StampMeaning m);

struct Frame {
  std::uint64_t id = 0;      ///< wrap-extended, strictly increasing across the device counter's wraps
  std::uint64_t raw_id = 0;  ///< the id as the device counts it (16-bit GigE block ids wrap 65535 -> 1)
  int width = 0;
  int height = 0;
  int stride = 0;  ///< bytes per row of the first plane (0 for mjpeg)
  PixelFormat format = PixelFormat::mono8;
  int bit_depth = 8;  ///< significant bits per sample (mono16 carries 10, 12 or 16)
  /// The first plane: all of a packed or single-buffer format (nv12/yu12 chroma follows the luma),
  /// the luma plane of a multi-planar buffer, or the JPEG of an mjpeg frame.
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;  ///< bytes at `data` that the device filled
  /// Keeps `data` valid; releasing the last copy returns the buffer to the backend.
  std::shared_ptr<const void> owner;

  /// The driver/kernel stamp on the canonical host clock, with its meaning.
  std::optional<HostTime> driver_stamp;
  StampMeaning stamp_meaning = StampMeaning::unknown;
  /// The stamp the camera embedded (device clock), when the camera provides one.
  std::optional<CameraTime> camera_stamp;
  /// The camera's stamp (device clock) of the trigger edge that started this exposure, where the
  /// camera reports one (a GenICam frame-trigger event); a triggered frame's delay is from it.
  std::optional<CameraTime> trigger_latch;
  /// When the frame reached our process (host clock, read as the frame was taken from the backend).
  HostTime arrival{};
  std::optional<Duration> exposure;
  std::optional<double> gain;
  /// The backend delivered the frame with missing data (lost packets, short buffer).
  bool incomplete = false;
};

}  // namespace timerig::drivers::camera
