// timerig: the command. It hands `timerig db ...` to timerig-db and every other command to
// timerig-bench, both beside it (the same command line, by exec: same process, signals and exit
// code). It links nothing but libcap, so it adds a millisecond or two to either.
//
// Why: the bench commands link every device stack (libcamera, Aravis, OpenCV, hidapi, libusb ...),
// whose ~85 shared libraries the loader maps and relocates before main() runs, ~0.1 s on every
// start. A calibration-store query needs none of them, and a lab scripts many queries: timerig-db
// links only the store and starts in a fraction of that.

#include <sys/capability.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace {

/// The subcommand: the first argument after the global flags.
std::string_view subcommand(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a != "-v" && a != "--verbose" && a != "-q" && a != "--quiet") {
      return a;
    }
  }
  return {};
}

/// Capabilities given to this file (`setcap cap_sys_time+ep build/timerig`, for PPS capture) stay
/// with the bench commands across the exec: each permitted one is raised as ambient. Root keeps
/// its own; an unprivileged process without file capabilities has none to pass.
void pass_capabilities_on() {
  if (::geteuid() == 0) {
    return;
  }
  cap_t caps = cap_get_proc();
  if (caps == nullptr) {
    return;
  }
  // The permitted set, raised into the inheritable one (ambient needs both), then as ambient.
  cap_value_t permitted[64];
  int count = 0;
  const auto last = static_cast<cap_value_t>(cap_max_bits());
  for (cap_value_t c = 0; c < last && count < 64; ++c) {
    cap_flag_value_t flag = CAP_CLEAR;
    if (cap_get_flag(caps, c, CAP_PERMITTED, &flag) == 0 && flag == CAP_SET) {
      permitted[count++] = c;
    }
  }
  if (count > 0 && cap_set_flag(caps, CAP_INHERITABLE, count, permitted, CAP_SET) == 0 && cap_set_proc(caps) == 0) {
    for (int i = 0; i < count; ++i) {
      (void)cap_set_ambient(permitted[i], CAP_SET);
    }
  }
  cap_free(caps);
}

}  // namespace

int main(int argc, char** argv) {
  // Only libc and libcap here (no libstdc++ to load): the path of the executable to run is this
  // one's folder and its name.
  char target[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", target, sizeof(target) - 1);
  target[n > 0 ? n : 0] = '\0';
  char* slash = std::strrchr(target, '/');
  const std::size_t dir_length = slash != nullptr ? static_cast<std::size_t>(slash - target + 1) : 0;
  const char* name = subcommand(argc, argv) == "db" ? "timerig-db" : "timerig-bench";
  if (dir_length + std::strlen(name) + 1 > sizeof(target)) {
    std::fprintf(stderr, "error: the path of %s is too long\n", name);
    return 127;
  }
  std::strcpy(target + dir_length, name);
  pass_capabilities_on();
  ::execv(target, argv);
  std::fprintf(stderr, "error: cannot run %s: %s (it is built beside timerig)\n", target, std::strerror(errno));
  return 127;
}
