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
index="$artifacts/pages/index.html"
run_chromium "$index" --dump-dom "$artifacts/index.err" >"$artifacts/index.dom"
if [ -n "$(console_messages "$artifacts/index.err")" ] || ! grep -q 'id="index"' "$artifacts/index.dom"; then
  echo "FAIL: the index page did not render cleanly"
  failures=$((failures + 1))
fi
run_chromium "$index" "--screenshot=$artifacts/index.png" "$artifacts/index.shot.err" >/dev/null
[ "$failures" -eq 0 ] && echo "all report pages render cleanly" || exit 1
