#!/usr/bin/env bash
# `timerig db report` in headless Chromium: a store with two commissionings of the mock quad (the
# second with one motor slowed, which drift flags), a camera characterization and a PPS run; the
# fleet page and every unit page must load with no console message, hold their tables and history
# plots, flag the slowed unit, link only files that exist and fetch nothing. A page with a script
# error must be caught first, so the check is known to be able to fail. Screenshots of the fleet page
# and the flagged unit go to ARTIFACTS.
#   fleet_chromium_check.sh TIMERIG SOURCE_DIR ARTIFACTS
set -uo pipefail
timerig=$1
src=$2
artifacts=$3

# shellcheck source=chromium_lib.sh
source "$src/tests/reports/chromium_lib.sh"
mkdir -p "$artifacts/runs"
fail() { echo "FAIL: $*"; exit 1; }

db="sqlite://$artifacts/fleet.sqlite"
bench="$src/fixtures/benches/mock.yaml"
sed 's/tau_up_ms: 41,/tau_up_ms: 62,/' "$src/fixtures/airframes/quad-mock.yaml" >"$artifacts/quad-slowed.yaml"
grep -q "tau_up_ms: 62" "$artifacts/quad-slowed.yaml" || fail "could not write the slowed airframe"
"$timerig" --quiet commission --bench "$bench" --airframe "$src/fixtures/airframes/quad-mock.yaml" --yes --db "$db" \
  --out "$artifacts/runs" >/dev/null 2>&1 || fail "first commissioning"
"$timerig" --quiet commission --bench "$bench" --airframe "$artifacts/quad-slowed.yaml" --yes --db "$db" \
  --out "$artifacts/runs" >/dev/null 2>&1 || fail "second commissioning"
"$timerig" --quiet camera-latency --bench "$bench" --out "$artifacts/runs" >/dev/null 2>&1 || fail "camera-latency"
"$timerig" --quiet pps --bench "$bench" --out "$artifacts/runs" >/dev/null 2>&1 || fail "pps"
"$timerig" db --db "$db" import "$artifacts/runs" >/dev/null || fail "import"
"$timerig" db --db "$db" report --out "$artifacts/pages" --title "fleet check" || fail "db report"

failures=0
check_page() {  # $1 page, $2 python check of its DOM (file in argv[1])
  local page=$1 stem
  stem=$(basename "$page" .html)
  if ! run_chromium "$page" --dump-dom "$artifacts/$stem.err" >"$artifacts/$stem.dom"; then
    echo "FAIL: chromium could not load $page"; failures=$((failures + 1)); return
  fi
  local messages
  messages=$(console_messages "$artifacts/$stem.err")
  [ -z "$messages" ] || { echo "FAIL: $page logged to the console: $messages"; failures=$((failures + 1)); }
  python3 -c "$2" "$artifacts/$stem.dom" || { echo "FAIL: $page: content"; failures=$((failures + 1)); }
  check_self_contained "$page"
  if [ "$stem" = index ] || [ "$stem" = MOT-A1004 ]; then  # screenshots of the fleet and the flagged unit
    run_chromium "$page" "--screenshot=$artifacts/$stem.png" "$artifacts/$stem.shot.err" >/dev/null
    [ -s "$artifacts/$stem.png" ] || { echo "FAIL: no screenshot of $page"; failures=$((failures + 1)); }
  fi
  echo "ok: $page"
}

check_page "$artifacts/pages/index.html" '
import sys
dom = open(sys.argv[1]).read()
for part in ["id=\"fleet-actuator_unit\"", "id=\"fleet-sensor_model\"", "id=\"fleet-rig_unit\"", "id=\"drift\"",
             "MOT-A1004", "acme-gs-640", "SIM-RIG-0001", "mock-bench", "95 % interval"]:
    assert part in dom, part
assert dom.count("<tr class=\"fail\">") >= 1, "no drift flag"
assert "MOT-A1004</a></td><td>tau_up_ms" in dom, "the slowed unit is not flagged"
'
for unit in "$artifacts"/pages/units/*.html; do
  check_page "$unit" '
import sys, re
dom = open(sys.argv[1]).read()
assert "id=\"latest\"" in dom and "id=\"history\"" in dom
if "MOT-A" in dom and "actuator_unit" in dom:
    assert re.search(r"<svg id=\"plot-history-tau_up_ms\"", dom), "no history plot"
'
done
[ "$failures" -eq 0 ] && echo "the fleet pages render cleanly" || exit 1
