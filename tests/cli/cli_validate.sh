#!/usr/bin/env bash
# `timerig validate --bench` runs every device section's own checks without opening a device: a
# misspelled key in any section (camera, camera.mock, led, trigger, pps, can, rig, load) exits 2
# naming file:line:key, and a bench of real devices that do not exist here validates cleanly.
#   cli_validate.sh TIMERIG SOURCE_DIR
set -uo pipefail
timerig=$1
src=$2
source "$src/tests/support/cli_prelude.sh"

# misspelled NAME ANCHOR LINE KEY: the demo bench with LINE inserted after the line ANCHOR must
# fail validation at LINE's line, naming KEY.
misspelled() {
  local name=$1 anchor=$2 line=$3 key=$4
  local bench="$work/$name.yaml"
  python3 - "$src/fixtures/benches/mock.yaml" "$bench" "$anchor" "$line" <<'PY'
import sys
src, dst, anchor, line = sys.argv[1:]
lines = open(src).read().split("\n")
at = lines.index(anchor)
lines.insert(at + 1, line)
open(dst, "w").write("\n".join(lines))
PY
  local lineno
  lineno=$(grep -nxF -- "$line" "$bench" | cut -d: -f1)
  "$timerig" validate --bench "$bench" >"$work/$name.out" 2>"$work/$name.err"
  local rc=$?
  [ $rc -eq 2 ] || fail "$name: validate exited $rc, expected 2: $(cat "$work/$name.err")"
  grep -q "$name.yaml:$lineno:.*$key" "$work/$name.err" ||
    fail "$name: expected $name.yaml:$lineno and $key in: $(cat "$work/$name.err")"
  echo "ok: $name -> $(cat "$work/$name.err")"
}

misspelled camera "  model: acme-gs-640" "  modle: acme" "camera.modle"
misspelled camera-mock "    fps: 30" "    fsp: 30" "camera.mock.fsp"
misspelled led "  channel: 0" "  chanel: 1" "led.chanel"
misspelled trigger "  channel: 1" "  chanel: 2" "trigger.chanel"
misspelled pps "  rig_channel: 0            # the PPS wire also goes to rig input 0 (sync truth check)" "  rig_chanel: 0" "pps.rig_chanel"
misspelled can "  interface: can0" "  bitrat: 500000" "can.bitrat"
misspelled rig "  serial: SIM-RIG-0001" "  lead_time: 50" "rig.lead_time"
misspelled load "load:" "  cpu_thread: 2" "load.cpu_thread"

# Real devices that are not on this machine: nothing is opened, so the bench validates.
cat >"$work/real.yaml" <<'YAML'
bench: real-devices-elsewhere
rig: {driver: hid, path: /dev/nonexistent-hidraw}
camera: {driver: aravis, device_id: no-such-camera, trigger: line1, exposure_us: 500}
led: {driver: gpiod, chip: gpiochip9, line: 3}
trigger: {driver: rig, channel: 1}
pps: {driver: rfc2783, device: /dev/nonexistent-pps, rig_channel: 0}
can: {driver: socketcan, interface: nocan0}
YAML
"$timerig" validate --bench "$work/real.yaml" >"$work/real.out" 2>&1 || fail "a bench of absent devices must validate: $(cat "$work/real.out")"
grep -q "6 device(s)" "$work/real.out" || fail "validate did not count the devices: $(cat "$work/real.out")"
# ... and a misspelled key of a real backend is its backend's to find.
sed 's/device_id: no-such-camera/device_idd: no-such-camera/' "$work/real.yaml" >"$work/real-typo.yaml"
"$timerig" validate --bench "$work/real-typo.yaml" 2>"$work/real-typo.err"
[ $? -eq 2 ] || fail "a misspelled aravis key must exit 2"
grep -q "real-typo.yaml:3:.*camera.device_idd" "$work/real-typo.err" || fail "aravis key: $(cat "$work/real-typo.err")"
echo "all device sections are checked by validate"
