#include "drivers/camera/libjpeg_errors.hpp"

namespace timerig::drivers::camera {

namespace {

void on_error(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<ErrorManager*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}

void on_message(j_common_ptr cinfo, int level) {
  if (level >= 0) {
    return;  // trace messages
  }
  auto* err = reinterpret_cast<ErrorManager*>(cinfo->err);
  if (err->warnings++ == 0) {
    (*cinfo->err->format_message)(cinfo, err->first_warning);
  }
}

}  // namespace

jpeg_error_mgr* install_error_manager(ErrorManager& err) {
  jpeg_error_mgr* pub = jpeg_std_error(&err.pub);
  err.pub.error_exit = on_error;
  err.pub.emit_message = on_message;
  err.warnings = 0;
  return pub;
}

}  // namespace timerig::drivers::camera
