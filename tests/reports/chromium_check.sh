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

chromium_bin=$(command -v chromium || true)
if [ -z "$chromium_bin" ]; then
  echo "SKIP: chromium is not installed (Debian package 'chromium')"
  exit 77
fi

rm -rf "$artifacts"
mkdir -p "$artifacts/records" "$artifacts/pages"
profiles=$(mktemp -d)
trap 'rm -rf "$profiles"' EXIT

# Runs chromium on a page: $1 page, $2 what to do (--dump-dom or --screenshot=PATH); stderr to $3.
run_chromium() {
  local profile
  profile=$(mktemp -d -p "$profiles")
  timeout 90 "$chromium_bin" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --user-data-dir="$profile" \
    --enable-logging=stderr --v=0 --window-size=1280,2000 "$2" "file://$1" 2>"$3"
}

console_messages() { grep -E ':CONSOLE[:(]' "$1" || true; }

# The negative control: the same check on a page with a script error must see it.
control="$artifacts/control.html"
printf '<!DOCTYPE html><html><head><link rel="icon" href="data:,"></head><body><script>not_defined();</script></body></html>' >"$control"
run_chromium "$control" --dump-dom "$artifacts/control.err" >/dev/null
if [ -z "$(console_messages "$artifacts/control.err")" ]; then
  echo "FAIL: the console check did not see the control page's script error"
  exit 1
fi
rm -f "$control" "$artifacts/control.err"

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
  for href in $(grep -o 'href="[^"]*"' "$page" | sed 's/^href="//; s/"$//' | grep -v '^data:'); do
    case "$href" in
      http:* | https:* | //*) echo "FAIL: $page links the network: $href"; failures=$((failures + 1)) ;;
      *) [ -e "$artifacts/pages/$href" ] || { echo "FAIL: $page links a missing file: $href"; failures=$((failures + 1)); } ;;
    esac
  done
  if grep -qiE '<script|src="https?:|@import|@font-face' "$page"; then
    echo "FAIL: $page is not self-contained"
    failures=$((failures + 1))
  fi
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
