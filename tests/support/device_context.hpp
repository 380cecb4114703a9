#pragma once
// A DeviceContext for tests that open one backend by hand on a runtime of their own, without a
// session: no rig, no airframe.

#include "core/errors.hpp"
#include "drivers/device_context.hpp"

namespace timerig::test {

class RuntimeOnlyContext final : public drivers::DeviceContext {
 public:
  explicit RuntimeOnlyContext(Runtime& runtime) : runtime_(runtime) {}
  [[nodiscard]] Runtime& runtime() override { return runtime_; }
  [[nodiscard]] drivers::RigChannels& rig_channels() override { throw BadInput("this test has no rig"); }
  [[nodiscard]] const config::Airframe* airframe() const override { return nullptr; }

 private:
  Runtime& runtime_;
};

}  // namespace timerig::test
