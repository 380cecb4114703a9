#!/usr/bin/env bash
# cli_monitor.sh TIMERIG SOURCE_DIR
set -uo pipefail
timerig=$1
src=$2
# shellcheck source=../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"

"$timerig" monitor --bench "$src/fixtures/benches/mock.yaml" --duration 10s --json-lines "$work/ok.jsonl" >"$work/ok.txt" ||
  fail "the mock bench without a budget should raise no alarm"
[ "$(grep -c '"adapter":"pipeline"' "$work/ok.jsonl")" -eq 10 ] || fail "expected 10 pipeline JSON lines (1 Hz for 10 s)"
[ "$(grep -c '"adapter":"rig-sync"' "$work/ok.jsonl")" -eq 10 ] || fail "expected 10 rig-sync JSON lines (the bench has a rig)"
grep -q "p99=" "$work/ok.txt" || fail "no health lines"

cat >"$work/stall.yaml" <<YAML
bench: stall
seed: 5
rig: {driver: sim, serial: S}
procedures:
  monitor: {window_s: 5, stale_after_ms: 400}
  pipeline_latency:
    rate_hz: 25
    stages: [{name: s, dist: uniform, min_ms: 2, max_ms: 6}]
    stalls: [{at_s: 6, for_s: 2}]
YAML
"$timerig" monitor --bench "$work/stall.yaml" --duration 12s --json-lines "$work/stall.jsonl" >"$work/stall.txt"
[ $? -eq 1 ] || fail "a stalled publisher must make monitor exit 1"
python3 - "$work/stall.jsonl" <<'PY' || fail "stale alarms at the wrong times"
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
stale = [round(l["t_s"]) for l in lines if any("stale" in a for a in l["alarms"])]
assert stale == [7, 8], stale
for l in lines:
    assert {"p50_ms", "p99_ms", "staleness_ms", "adapter", "alarms"} <= l.keys()
PY
echo "cli monitor ok"
