#!/usr/bin/env bash
# `timerig monitor` on the rig firmware under QEMU (fixtures/benches/qemu.yaml): the real rig's
# clock sync as the rig-sync adapter, in host time, for 8 s: every second has a line, exchanges come
# back (round trips > 0), readings carry residual, uncertainty and convergence, and the sync
# converges at the bench's declared converge_us.
#   cli_monitor_qemu.sh TIMERIG SOURCE_DIR FIRMWARE
set -uo pipefail
timerig=$1
src=$2
firmware=$3
# shellcheck source=../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"
qemu_bench "$firmware"

"$timerig" monitor --bench "$work/qemu.yaml" --duration 8s --json-lines "$work/q.jsonl" >"$work/q.txt"
rc=$?
cat "$work/q.txt"
[ $rc -le 1 ] || fail "monitor on the QEMU rig exited $rc"
python3 - "$work/q.jsonl" <<'PY' || fail "rig-sync lines"
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
assert len(lines) == 8 and all(l["adapter"] == "rig-sync" for l in lines), lines
assert all(l["n"] > 0 and l["p50_ms"] > 0 for l in lines), lines
readings = [l["sync"] for l in lines if "sync" in l]
assert len(readings) >= 5, readings
assert all({"residual_us", "uncertainty_us", "converged", "allowance_us"} <= r.keys() for r in readings)
# qemu.yaml declares converge_us: 1000, which the emulated link's sync reaches within seconds.
assert any(r["converged"] for r in readings), readings
PY
echo "cli monitor qemu ok"
