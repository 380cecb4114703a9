#pragma once
// libjpeg's error handling for a C++ caller. libjpeg reports fatal errors through error_exit, which
// must not return: it jumps back to the caller's setjmp (ErrorManager::jump), with the message kept.
// Warnings (corrupt or missing data that libjpeg papers over with grey or zeros) are counted and the
// first one kept, so the caller can turn them into an error after the call. Include after
// <cstdio> (jpeglib.h needs FILE and size_t declared first).

#include <csetjmp>
#include <cstdio>

#include <jpeglib.h>

namespace timerig::drivers::camera {

struct ErrorManager {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
  char first_warning[JMSG_LENGTH_MAX];
  int warnings;
};

/// Points `err` at the handlers below; returns what libjpeg's `err` field takes.
jpeg_error_mgr* install_error_manager(ErrorManager& err);

}  // namespace timerig::drivers::camera
