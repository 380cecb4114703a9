// The few C++ runtime hooks a freestanding image needs. Nothing here allocates.

extern "C" {
// Called if a pure virtual function is ever reached through a half-built object: a bug, so stop.
[[noreturn]] void __cxa_pure_virtual() {
  while (true) {
  }
}
// Static objects are never destroyed on the MCU (main never returns).
void* __dso_handle = nullptr;
}
