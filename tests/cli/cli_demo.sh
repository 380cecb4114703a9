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
for proc in pipeline-latency budget; do
  grep -q "<td>$proc</td>" "$out/index.html" || fail "index lacks the $proc step"
done

# Two runs under one seed produce records identical except for record_id (and the budget's file).
"$timerig" --quiet demo --out "$out.again" >/dev/null 2>&1 || fail "second run"
python3 - "$out" "$out.again" <<'PY' || fail "reruns differ"
import json, glob, sys
def load(d):
    out = {}
    for f in sorted(glob.glob(d + "/*.json")):
        r = json.load(open(f))
        r.pop("record_id")
        out.setdefault(r["procedure"]["name"] + r["conditions"], r)
    return out
a, b = load(sys.argv[1]), load(sys.argv[2])
assert a.keys() == b.keys(), (a.keys(), b.keys())
for k in a:
    assert a[k] == b[k], k
PY
rm -rf "$out.again"
echo "cli demo ok"
