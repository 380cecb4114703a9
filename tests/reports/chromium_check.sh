#!/usr/bin/env bash
# Renders report pages in headless Chromium and checks that each loads with no console message,
# holds an SVG element for every plot its record declares, and links only files that exist. A page
# with a deliberate script error must be caught first, so the check is known to be able to fail.
# A screenshot of every page is left in ARTIFACTS for CI.
#   chromium_check.sh TIMERIG SOURCE_DIR ARTIFACTS
set -uo pipefail
timerig=$1
src=$2
artifacts=$3

# shellcheck source=chromium_lib.sh
source "$src/tests/reports/chromium_lib.sh"
mkdir -p "$artifacts/records" "$artifacts/pages"

# Every procedure the binary has (through the demo, which runs them all), plus a record that uses
# every plot kind of the contract.
cp "$src/tests/reports/data/all-plot-kinds.json" "$artifacts/records/"
"$timerig" --quiet demo --out "$artifacts/demo" >/dev/null 2>&1 || { echo "FAIL: demo"; exit 1; }
cp "$artifacts"/demo/*.json "$artifacts/records/"
"$timerig" report "$artifacts"/records/*.json --out "$artifacts/pages" --title "chromium check" || exit 1

failures=0
for record in "$artifacts"/records/*.json; do
  stem=$(basename "$record" .json)
  page="$artifacts/pages/$stem.html"
  if ! run_chromium "$page" --dump-dom "$artifacts/$stem.err" >"$artifacts/$stem.dom"; then
    echo "FAIL: chromium could not load $page"
    failures=$((failures + 1))
    continue
  fi
  messages=$(console_messages "$artifacts/$stem.err")
  if [ -n "$messages" ]; then
    echo "FAIL: $page logged to the console:"
    echo "$messages"
    failures=$((failures + 1))
  fi
  ids=$(python3 -c 'import json,re,sys
r=json.load(open(sys.argv[1]))
for p in r.get("raw",{}).get("plots",[]): print("plot-"+re.sub(r"[^A-Za-z0-9_-]","-",p["id"]))' "$record")
  [ -n "$ids" ] || { echo "FAIL: $record declares no plots"; failures=$((failures + 1)); }
  for id in $ids; do
    if ! grep -q "<svg id=\"$id\"" "$artifacts/$stem.dom"; then
      echo "FAIL: $page has no <svg id=\"$id\"> in the rendered DOM"
      failures=$((failures + 1))
    fi
  done
  check_self_contained "$page"
  run_chromium "$page" "--screenshot=$artifacts/$stem.png" "$artifacts/$stem.shot.err" >/dev/null
  if [ ! -s "$artifacts/$stem.png" ]; then
    echo "FAIL: no screenshot of $page"
    failures=$((failures + 1))
  else
    echo "ok: $page ($(echo "$ids" | wc -w) plots), screenshot $artifacts/$stem.png"
  fi
done
# What the pages must not show: a rolling-shutter timing plot drawn as a flat strip (it is points
# with the fitted line), nested results printed as raw JSON.
for dom in "$artifacts"/*camera_latency*.dom; do
  [ -e "$dom" ] || continue
  python3 - "$dom" <<'PY' || { echo "FAIL: $dom: the shutter plot is not points with a fit line"; failures=$((failures + 1)); }
import re, sys
dom = open(sys.argv[1]).read()
m = re.search(r'<svg id="plot-camera_latency_(rolling|global)_shutter".*?</svg>', dom, re.S)
assert m, "no shutter plot"
svg = m.group(0)
assert svg.count("<circle") >= 8, "too few flash points"
if m.group(1) == "rolling":
    assert "<polyline" in svg, "no fit line"
PY
done
if grep -lE '<(code|pre)>[{[]' "$artifacts"/pages/*.html; then
  echo "FAIL: a report prints nested values as raw JSON"
  failures=$((failures + 1))
fi
index="$artifacts/pages/index.html"
run_chromium "$index" --dump-dom "$artifacts/index.err" >"$artifacts/index.dom"
if [ -n "$(console_messages "$artifacts/index.err")" ] || ! grep -q 'id="index"' "$artifacts/index.dom"; then
  echo "FAIL: the index page did not render cleanly"
  failures=$((failures + 1))
fi
# History plots never span an axis of no time (records started at one instant are ordered instead).
python3 - "$artifacts/index.dom" <<'PY' || { echo "FAIL: a history plot draws an axis of no span"; failures=$((failures + 1)); }
import re, sys
dom = open(sys.argv[1]).read()
for svg in re.findall(r'<svg id="plot-history-.*?</svg>', dom, re.S):
    assert "days since first record" not in svg or ">-1<" not in svg, "an axis from -1 to 1 days"
PY
run_chromium "$index" "--screenshot=$artifacts/index.png" "$artifacts/index.shot.err" >/dev/null
[ "$failures" -eq 0 ] && echo "all report pages render cleanly" || exit 1
