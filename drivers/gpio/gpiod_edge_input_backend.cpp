// `{driver: gpiod, chip: gpiochip0, line: 17, debounce_us: 0, kernel_stamps: monotonic|realtime}`:
// rising edges of a host GPIO line with the kernel's stamps (libgpiod v1), polled while the
// runtime waits. Kernels before 5.7 stamp GPIO events on CLOCK_REALTIME.

#include <algorithm>

#include "drivers/edges/edge_input_registry.hpp"
#include "drivers/edges/rfc2783/rfc2783_source.hpp"
#include "drivers/gpio/gpiod_edge_source.hpp"

namespace timerig::drivers {

EdgeInputBackend gpiod_edge_input_backend() {
  return {"gpiod", [](const config::DeviceConfig& section, const config::Bench&) -> EdgeInputRegistry::Opener {
            const auto& node = section.node;
            auto keys = edge_section_keys();
            keys.insert(keys.end(), {"chip", "line", "debounce_us", "kernel_stamps"});
            node.expect_keys(keys);
            (void)edge_rig_channel(section);
            (void)edge_declared_latency(section);
            GpiodEdgeOptions o;
            o.chip = node.string("chip");
            o.offset = static_cast<unsigned>(node.integer("line", config::Range::between(0, 4095)));
            o.edges = EdgeRequest::rising;
            o.debounce = from_microseconds(node.number_or("debounce_us", 0.0, config::Range::non_negative()));
            // The bench's edge input carries a PPS: gaps in its 1 s train are counted.
            o.expected_period = seconds(1);
            const bool realtime = node.choice_or("kernel_stamps", {"monotonic", "realtime"}, "monotonic") == "realtime";
            return [section, o, realtime](DeviceContext& context) mutable {
              Runtime& runtime = context.runtime();
              if (runtime.world() != nullptr) {
                section.node.fail("driver", "mock on a simulated bench (a gpiod line needs real devices)");
              }
              if (realtime) {
                o.realtime_minus_monotonic = measure_realtime_minus_monotonic();
              }
              auto source = std::make_unique<GpiodEdgeSource>(o);
              auto pump = runtime.add_pump(
                  [raw = source.get()](Duration max_wait) { raw->poll(std::min(max_wait, milliseconds(200))); });
              auto input = std::make_unique<EdgeInput>();
              input->unit = source->name();
              input->edges = std::move(source);
              input->model = "gpiod";
              return Opened<EdgeInput>{std::move(input), std::move(pump)};
            };
          }};
}

}  // namespace timerig::drivers
