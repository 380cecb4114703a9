#!/usr/bin/env bash
# A procedure whose device cannot be opened says why on stderr (not only in its record's phase),
# exits 3 and still writes its record; a camera without a trigger input is refused by trigger-sync
# naming the backends that have one.
#   cli_phase_errors.sh TIMERIG SOURCE_DIR
set -uo pipefail
timerig=$1
src=$2
source "$src/tests/support/cli_prelude.sh"

cat >"$work/hid.yaml" <<'YAML'
bench: no-such-rig
rig: {driver: hid, path: /dev/nonexistent}
YAML
"$timerig" sync --bench "$work/hid.yaml" --duration 5s --out "$work/sync" >"$work/sync.out" 2>"$work/sync.err"
rc=$?
cat "$work/sync.out" "$work/sync.err"
[ $rc -eq 3 ] || fail "sync on a rig that cannot be opened exited $rc, expected 3"
grep -q "hid: cannot open /dev/nonexistent" "$work/sync.err" || fail "stderr must say the rig could not be opened"
grep -q "No such file or directory" "$work/sync.err" || fail "stderr must say why"
ls "$work"/sync/*.json >/dev/null 2>&1 || fail "the record must still be written"

cat >"$work/pps.yaml" <<'YAML'
bench: no-such-pps
pps: {driver: rfc2783, device: /dev/nonexistent-pps}
YAML
"$timerig" pps --bench "$work/pps.yaml" --duration 5s --out "$work/pps" >/dev/null 2>"$work/pps.err"
rc=$?
cat "$work/pps.err"
[ $rc -eq 3 ] || fail "pps on a PPS device that cannot be opened exited $rc, expected 3"
grep -q "phase acquire" "$work/pps.err" && grep -q "nonexistent-pps" "$work/pps.err" ||
  fail "stderr must name the phase and the device"

cat >"$work/v4l2.yaml" <<'YAML'
bench: uvc-camera
camera: {driver: v4l2, device: /dev/video99}
YAML
"$timerig" trigger-sync --bench "$work/v4l2.yaml" --out "$work/ts" >/dev/null 2>"$work/ts.err"
rc=$?
cat "$work/ts.err"
grep -q "mock, aravis" "$work/ts.err" || fail "trigger-sync must name the cameras with a trigger input"
echo "phase errors reach stderr"
