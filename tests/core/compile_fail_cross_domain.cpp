// Compiled by ctest with one TIMERIG_CASE_* defined. Every case but `control` must fail to compile:
// stamps of different clock domains neither subtract nor compare, and two stamps never add.
#include "core/time/timestamp.hpp"

int main() {
  using namespace timerig;
  const HostTime host = HostTime::from_ns(1000);
  const RigTime rig = RigTime::from_ns(2000);
  const CameraTime cam = CameraTime::from_ns(3000);
  (void)rig;
  (void)cam;
#if defined(TIMERIG_CASE_control)
  const Duration d = host - HostTime::from_ns(10);  // same domain: fine
  return static_cast<int>(d.count() % 2);
#elif defined(TIMERIG_CASE_host_minus_rig)
  const auto d = host - rig;
  return static_cast<int>(d.count());
#elif defined(TIMERIG_CASE_compare_host_camera)
  return host < cam ? 1 : 0;
#elif defined(TIMERIG_CASE_host_plus_host)
  const auto t = host + host;
  return static_cast<int>(t.ns());
#else
#error "define one TIMERIG_CASE_*"
#endif
}
