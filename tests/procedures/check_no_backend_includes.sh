#!/usr/bin/env bash
# A procedure sees devices through their capabilities only: no file under procedures/ may include a
# backend's header (mock, v4l2, libcamera, aravis, socketcan, gpiod, rfc2783, hid, usb, serial,
# qemu, the sim rig, a message pipeline's backends). The pattern is first shown to catch one line of
# each, so this check can fail.
#   check_no_backend_includes.sh SOURCE_DIR
set -uo pipefail
src=$1
backend='#include "(drivers|rig)/[^"]*(mock|v4l2|libcamera|aravis|socketcan|gpiod|gpio/|rfc2783|hid_link|usb_link|serial_link|qemu|sim_rig|pipeline/[a-z_]+/)'

for sample in drivers/camera/mock/mock_camera.hpp drivers/camera/v4l2/v4l2_camera.hpp \
  drivers/camera/libcamera/libcamera_camera.hpp drivers/camera/aravis/aravis_camera.hpp \
  drivers/can/socketcan/socketcan_bus.hpp drivers/gpio/gpiod_edge_source.hpp \
  drivers/edges/rfc2783/rfc2783_source.hpp rig/host/hid_link.hpp rig/host/usb_link.hpp \
  rig/host/serial_link.hpp rig/qemu/qemu_link.hpp rig/sim/sim_rig.hpp drivers/can/mock/mock_esc.hpp \
  drivers/pipeline/mock/mock_latency_pipeline.hpp drivers/pipeline/mock/mock_pipeline_config.hpp \
  drivers/pipeline/camera/camera_pipeline.hpp; do
  if ! echo "#include \"$sample\"" | grep -qE "$backend"; then
    echo "FAIL: the check would not see an include of $sample"
    exit 1
  fi
done
for capability in drivers/camera/frame_source.hpp drivers/output/pulse_output.hpp rig/host/rig_device.hpp \
  drivers/pipeline/message_pipeline.hpp; do
  if echo "#include \"$capability\"" | grep -qE "$backend"; then
    echo "FAIL: the check would refuse the capability header $capability"
    exit 1
  fi
done

found=$(grep -rnE "$backend" "$src/procedures" --include='*.cpp' --include='*.hpp' || true)
if [ -n "$found" ]; then
  echo "FAIL: procedures include backend headers (open devices through the session instead):"
  echo "$found"
  exit 1
fi
# Nor may a backend live under procedures/, where the include check above cannot see it: no file
# named for a mock or simulated device, no class that is one.
found=$(find "$src/procedures" \( -iname '*mock*' -o -iname 'sim_*' \) -print)
found+=$(grep -rnE "^(class|struct) (Mock|Sim)[A-Z]" "$src/procedures" --include='*.cpp' --include='*.hpp' || true)
if [ -n "$found" ]; then
  echo "FAIL: a mock or simulated device under procedures/ (it belongs beside its capability in drivers/):"
  echo "$found"
  exit 1
fi
echo "ok: no file under procedures/ includes a backend header or holds a mock device"
