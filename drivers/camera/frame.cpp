#include "drivers/camera/frame.hpp"

namespace timerig::drivers::camera {

std::string to_string(StampMeaning m) {
  switch (m) {
    case StampMeaning::start_of_exposure:
      return "start_of_exposure";
    case StampMeaning::end_of_readout:
      return "end_of_readout";
    case StampMeaning::end_of_frame:
      return "end_of_frame";
    case StampMeaning::buffer_dequeued:
      return "buffer_dequeued";
    case StampMeaning::unknown:
      break;
  }
  return "unknown";
}

}  // namespace timerig::drivers::camera
