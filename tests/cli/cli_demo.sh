#!/usr/bin/env bash
# cli_demo.sh TIMERIG SOURCE_DIR OUT
set -uo pipefail
timerig=$1
src=$2
out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out"

log=$("$timerig" demo --out "$out" 2>&1)
rc=$?
echo "$log"
[ $rc -eq 0 ] || fail "demo exited $rc"
grep -q '^\[1/' <<<"$log" || fail "no progress lines"
grep -q "^report: $out/index.html" <<<"$log" || fail "the demo must end by printing where the report is"
grep -q "^DB: " <<<"$log" || fail "the demo must say where the DB is (or why there is none)"
[ -s "$out/index.html" ] || fail "no index.html"

records=$(ls "$out"/*.json)
[ "$(echo "$records" | wc -l)" -ge 3 ] || fail "expected at least three records"
python3 "$src/tests/support/validate_records.py" "$src/fixtures/schema/record.schema.json" $records || fail "schema"
for r in $records; do
  stem=$(basename "$r" .json)
  [ -s "$out/$stem.html" ] || fail "no page for $r"
  [ -s "$out/$stem.csv" ] || fail "no CSV for $r"
  grep -q "href=\"$stem.html\"" "$out/index.html" || fail "index does not link $stem.html"
  grep -q 'href="index.html"' "$out/$stem.html" || fail "$stem.html does not link back to the index"
done
for proc in pipeline_latency budget; do
  grep -q "<td>$proc</td>" "$out/index.html" || fail "index lacks the $proc step"
done

# The demo's DB feeds a budget: fixtures/budgets/camera-from-db.yaml's first stage is the camera
# record's histogram, named through the DB (the fixture points at out/demo; this copy at $out).
sed "s|db: ../../out/demo/calibration.sqlite|db: $out/calibration.sqlite|" "$src/fixtures/budgets/camera-from-db.yaml" \
  >"$out.budget.yaml"
budget=$("$timerig" budget "$out.budget.yaml" --json --out "$out.budget") || fail "budget from the demo's DB"
rm -rf "$out.budget" "$out.budget.yaml"
python3 - "$budget" "$out" <<'PY' || fail "budget stage from the DB"
import glob, json, sys
j = json.loads(sys.argv[1])
[cam] = [r for r in map(lambda f: json.load(open(f)), glob.glob(sys.argv[2] + "/*.json"))
         if r["procedure"]["name"] == "camera_latency"]
stage = j["stages"][0]
assert stage["name"] == "camera_to_host", stage
for word in ("calibration.sqlite", "acme-gs-640", "measure_to_arrival_p99_us", cam["record_id"]):
    assert word in stage["source"], (word, stage["source"])
stored_p99_ms = cam["results"]["measure_to_arrival_us"]["p99"] / 1000
assert abs(stage["p99_ms"] - stored_p99_ms) < 0.05 * stored_p99_ms, (stage, stored_p99_ms)
assert j["p99_ms"] < j["sum_of_p99_ms"]
PY

# Two runs under one seed produce records identical except for record_id (and the budget's file)
# and the process's resident memory the endurance run measures (the real process, not the sim).
"$timerig" --quiet demo --out "$out.again" >/dev/null 2>&1 || fail "second run"
python3 - "$out" "$out.again" <<'PY' || fail "reruns differ"
import json, glob, sys
def load(d):
    out = {}
    for f in sorted(glob.glob(d + "/*.json")):
        r = json.load(open(f))
        r.pop("record_id")
        if r["conditions"] == "endurance":
            # The process's measured memory and what is computed from it; the verdicts stay.
            e = r["results"]["endurance"]
            for w in e["windows"]:
                w.pop("rss_kb")
            for k in ("memory_growth", "memory_trend_p_value", "memory_creep_kb"):
                e.pop(k)
            r["raw"]["plots"] = [p for p in r["raw"]["plots"] if p["id"] != "endurance-memory"]
            r["measurements"] = [m for m in r["measurements"] if not m["name"].startswith("endurance_memory")]
            r["notes"] = [n for n in r["notes"] if "memory growth" not in n]
        out.setdefault(r["procedure"]["name"] + r["conditions"], r)
    return out
a, b = load(sys.argv[1]), load(sys.argv[2])
assert a.keys() == b.keys(), (a.keys(), b.keys())
for k in a:
    assert a[k] == b[k], k
PY
rm -rf "$out.again"
echo "cli demo ok"
