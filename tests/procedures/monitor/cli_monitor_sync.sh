#!/usr/bin/env bash
# `timerig monitor` with the rig-sync adapter on simulated rigs: the mock bench's rig (spikes at
# its usual 3 %) raises no alarm over 40 s; the same rig reset at 25 s raises the sync-residual
# alarm on the first exchange after the reset and none before; an RTT spike burst from 20 s to 35 s
# raises sync alarms only inside the burst.
#   cli_monitor_sync.sh TIMERIG SOURCE_DIR
set -uo pipefail
timerig=$1
src=$2
# shellcheck source=../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"

bench="$src/fixtures/benches/mock.yaml"
sed 's/reset_at_s: \[\]/reset_at_s: [25]/' "$bench" >"$work/reset.yaml"
grep -q "reset_at_s: \[25\]" "$work/reset.yaml" || fail "could not write the reset bench"
sed 's/^      corrupt_prob: 0.002$/      corrupt_prob: 0.002\n      spike_burst: {at_s: 20, duration_s: 15, spike_prob: 0.5}/' "$bench" >"$work/burst.yaml"
grep -q "spike_burst" "$work/burst.yaml" || fail "could not write the burst bench"

"$timerig" monitor --bench "$bench" --duration 40s --json-lines "$work/quiet.jsonl" >"$work/quiet.txt" ||
  fail "the quiet rig must raise no alarm: $(grep ALARM "$work/quiet.txt")"
"$timerig" monitor --bench "$work/reset.yaml" --duration 40s --json-lines "$work/reset.jsonl" >"$work/reset.txt"
[ $? -eq 1 ] || fail "a rig reset must make monitor exit 1"
"$timerig" monitor --bench "$work/burst.yaml" --duration 40s --json-lines "$work/burst.jsonl" >"$work/burst.txt"
[ $? -eq 1 ] || fail "an RTT spike burst must make monitor exit 1"

python3 - "$work" <<'PY' || fail "sync readings or alarms wrong"
import json, sys
work = sys.argv[1]
def lines(name):
    return [json.loads(l) for l in open(f"{work}/{name}.jsonl") if '"rig-sync"' in l]
def sync_alarms(ls):
    return [round(l["t_s"]) for l in ls if any("sync" in a for a in l["alarms"])]

quiet = lines("quiet")
assert len(quiet) == 40, len(quiet)
readings = [l["sync"] for l in quiet if "sync" in l]
assert len(readings) >= 35, len(readings)          # nearly every second has an exchange checked
assert all({"residual_us", "uncertainty_us", "converged", "allowance_us"} <= r.keys() for r in readings)
converged = [r for r in readings if r["converged"]]
assert len(converged) >= 30, len(converged)         # converged within the first seconds
# A spiked exchange's sample is off by up to its path allowance; the others sit near the prediction.
fast = [r for r in converged if r["allowance_us"] < 500]
assert len(fast) >= 25, len(fast)
assert all(abs(r["residual_us"]) < 1000 for r in fast), [r["residual_us"] for r in fast]
assert all(abs(r["residual_us"]) <= 3 * r["uncertainty_us"] + r["allowance_us"] for r in converged)
assert all(l["n"] > 0 and l["p50_ms"] > 0 for l in quiet[1:]), "exchanges are the adapter's messages"
assert all(not l["alarms"] for l in quiet)

reset = lines("reset")
alarms = sync_alarms(reset)
assert alarms and alarms[0] in (26, 27), alarms     # the first exchange after the reset at 25 s
assert all(t >= 26 for t in alarms), alarms
first = next(l for l in reset if round(l["t_s"]) == alarms[0])
assert abs(first["sync"]["residual_us"]) > 1e6, first   # the rig counter restarted: seconds off
after = [l["sync"] for l in reset if round(l["t_s"]) == alarms[0] + 1 and "sync" in l]
assert after and not after[0]["converged"], after    # the estimator starts over

burst = lines("burst")
alarms = sync_alarms(burst)
assert alarms, "no sync alarm during the spike burst"
assert all(21 <= t <= 36 for t in alarms), alarms
PY
echo "cli monitor sync ok"
