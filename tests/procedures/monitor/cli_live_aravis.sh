#!/usr/bin/env bash
# The camera adapter on a real bench: Aravis's in-process fake camera (`trigger: software`, real
# host clock) through `timerig monitor` and `timerig pipeline-latency`, a few seconds each.
# Frames are counted, the latency (host arrival - driver stamp) is positive, JSON lines are written
# once a second, and the pipeline-latency record validates.
#   cli_live_aravis.sh TIMERIG SOURCE_DIR
set -uo pipefail
timerig=$1
src=$2
# shellcheck source=../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"
bench="$src/fixtures/benches/aravis-fake.yaml"

"$timerig" monitor --bench "$bench" --duration 4s --json-lines "$work/m.jsonl" >"$work/m.txt" ||
  fail "monitor on the fake camera: $(cat "$work/m.txt")"
cat "$work/m.txt"
"$timerig" pipeline-latency --bench "$bench" --duration 4s --out "$work/pl" >"$work/pl.txt" ||
  fail "pipeline-latency on the fake camera"

python3 - "$work" "$src/fixtures/schema/record.schema.json" <<'PY' || fail "live camera results"
import glob, json, sys
work, schema = sys.argv[1], sys.argv[2]
lines = [json.loads(l) for l in open(f"{work}/m.jsonl")]
assert len(lines) == 4 and all(l["adapter"] == "camera" for l in lines), lines
# The adapter triggers at 20 Hz; Aravis 0.8's Fake camera delivers at its own trigger frequency
# (25 Hz) whatever the software trigger does, so frames are counted, not matched to triggers.
assert lines[-1]["n"] >= 40, lines[-1]
assert all(l["p50_ms"] is not None and l["p50_ms"] > 0 for l in lines), lines
assert all(l["staleness_ms"] is not None and l["staleness_ms"] < 500 for l in lines), lines
assert all("sync" not in l for l in lines)

[path] = glob.glob(f"{work}/pl/pipeline-latency-*.json")
rec = json.load(open(path))
r = rec["results"]
assert r["source"] == "camera", r
assert r["camera"]["frames"] >= 40, r["camera"]
assert r["latency_ms"]["p50"] > 0, r["latency_ms"]
assert 10 <= r["rate_hz"] <= 30, r["rate_hz"]
names = {m["name"]: m for m in rec["measurements"]}
assert names["messages"]["value"] == r["camera"]["frames"] - r["camera"]["unstamped"]
import jsonschema  # python3-jsonschema, in scripts/install-deps.sh
jsonschema.validate(rec, json.load(open(schema)))
PY
echo "cli live aravis ok"
