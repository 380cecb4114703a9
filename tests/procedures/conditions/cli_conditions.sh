#!/usr/bin/env bash
# --conditions are real or refused: on a simulated bench a procedure whose simulated devices cannot
# feel the host's load refuses `loaded` (exit 2, naming what can), one without per-message
# latencies refuses `endurance`; pipeline-latency runs both and its record shows the traffic sent;
# on a bench with real devices any procedure runs the bench's real stressors for its whole run and
# its record shows what they achieved.
#   cli_conditions.sh TIMERIG SOURCE_DIR
set -uo pipefail
timerig=$1
src=$2
source "$src/tests/support/cli_prelude.sh"
mock="$src/fixtures/benches/mock.yaml"

refused() {
  local what=$1
  shift
  "$timerig" "$@" --out "$work/refused" >"$work/out" 2>"$work/err"
  local rc=$?
  [ $rc -eq 2 ] || fail "$what: exit $rc, expected 2 ($(cat "$work/err"))"
  grep -q "pipeline-latency" "$work/err" || fail "$what must name the procedure that can: $(cat "$work/err")"
  [ ! -d "$work/refused" ] || [ -z "$(ls "$work/refused")" ] || fail "$what wrote a record although refused"
  echo "ok: $what refused: $(cat "$work/err")"
}
refused "sync --conditions loaded" sync --bench "$mock" --conditions loaded --duration 10s
refused "pps --conditions endurance" pps --bench "$mock" --conditions endurance --duration 10s
refused "trigger-sync --conditions loaded" trigger-sync --bench "$mock" --conditions loaded --triggers 10

# The simulated pipeline under load: the record names the traffic that loaded it.
"$timerig" --quiet pipeline-latency --bench "$mock" --conditions loaded --duration 20s --out "$work/pl" ||
  [ $? -eq 1 ] || fail "pipeline-latency loaded"
python3 - "$work"/pl/*.json <<'PY' || fail "pipeline-latency load evidence"
import json, sys
r = json.load(open(sys.argv[1]))
load = r["results"]["load"]
assert load["settings"]["mock"]["traffic_hz"] == 600, load
assert load["achieved"]["traffic_messages"] > 10000, load   # 600 Hz for 20 s
assert r["conditions"] == "loaded"
PY

# A bench with real devices (Aravis' in-process fake camera) and real stressors: trigger-sync runs
# under them, and says what they achieved.
cat "$src/fixtures/benches/aravis-fake.yaml" - >"$work/loaded.yaml" <<'YAML'
load: {cpu_threads: 1, memory_mb: 16}
YAML
"$timerig" --quiet trigger-sync --bench "$work/loaded.yaml" --conditions loaded --triggers 10 --rate-hz 10 \
  --out "$work/ts" 2>"$work/ts.err"
rc=$?
[ $rc -le 1 ] || fail "trigger-sync loaded on the fake camera exited $rc: $(cat "$work/ts.err")"
python3 - "$work"/ts/*.json <<'PY' || fail "trigger-sync load evidence"
import json, sys
r = json.load(open(sys.argv[1]))
load = r["results"]["load"]
assert load["settings"]["cpu_threads"] == 1 and load["settings"]["memory_mb"] == 16, load
a = load["achieved"]
assert a["duration_s"] > 0.5 and a["cpu_iterations_per_s"] > 1e5 and a["memory_mb_rewritten_per_s"] > 0, a
PY
python3 "$src/tests/support/validate_records.py" "$src/fixtures/schema/record.schema.json" "$work"/pl/*.json "$work"/ts/*.json ||
  fail "schema"
echo "conditions are real or refused"
