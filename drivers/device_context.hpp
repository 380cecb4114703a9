#pragma once
// What a backend's open step may use besides its own checked section: the runtime (the clocks, the
// simulated world of a mocked bench, the I/O pumps of real devices), the bench's rig for devices
// on the rig's channels, and the airframe on the bench for simulated devices that model it. A
// session is the one context there is; tests may give their own.

#include <cstdint>
#include <memory>
#include <string>

#include "core/runtime/runtime.hpp"
#include "drivers/output/pulse_output.hpp"

namespace timerig::config {
class Airframe;
}

namespace timerig::drivers {

/// What a rig offers the devices wired to its channels.
class RigChannels {
 public:
  virtual ~RigChannels() = default;
  /// A pulse output on output `channel`, scheduled in canonical time through the rig's clock sync.
  virtual std::unique_ptr<PulseOutput> pulse_output(std::uint8_t channel, std::string name) = 0;
};

class DeviceContext {
 public:
  virtual ~DeviceContext() = default;
  [[nodiscard]] virtual Runtime& runtime() = 0;
  /// The channels of the bench's rig, its clock sync converged (the rig is opened once for the session).
  [[nodiscard]] virtual RigChannels& rig_channels() = 0;
  /// The airframe on the bench, for simulated devices that model it (a mock CAN bus's ESCs), or null.
  [[nodiscard]] virtual const config::Airframe* airframe() const = 0;
};

/// A device a backend opened, with the I/O pump a real runtime runs for it (empty when it needs
/// none); the pump goes before the device.
template <class Device>
struct Opened {
  std::unique_ptr<Device> device;
  Runtime::PumpRegistration pump;
};

}  // namespace timerig::drivers
