#!/usr/bin/env bash
# cli_unplugged.sh TIMERIG SOURCE_DIR: every rig-using subcommand on the mock bench whose rig is
# unplugged at 25 s exits 3 (device failure), says on stderr that its record is partial and why,
# and still writes that record and its report page; never a crash.
set -uo pipefail
timerig=$1
src=$2
# shellcheck source=../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"

# The rig's own mock block is the one right after its serial.
sed '/^  serial: SIM-RIG-0001$/{n;s/^  mock:$/  mock:\n    unplug_at_s: 25/}' \
  "$src/fixtures/benches/mock.yaml" > "$work/bench.yaml"
grep -q "^    unplug_at_s: 25$" "$work/bench.yaml" || fail "could not write the unplugging bench"

for cmd in "sync --duration 60s" "camera-latency" "pps --duration 60s" "trigger-sync" \
           "commission --airframe $src/fixtures/airframes/quad-mock.yaml --yes"; do
  out="$work/out-${cmd%% *}"
  # shellcheck disable=SC2086  # the subcommand and its flags, split on purpose
  "$timerig" $cmd --bench "$work/bench.yaml" --out "$out" > "$work/stdout" 2> "$work/stderr"
  rc=$?
  [ $rc -eq 3 ] || { cat "$work/stdout" "$work/stderr"; fail "$cmd: exit $rc, expected 3"; }
  grep -q "unplugged at 25 s" "$work/stderr" "$work/stdout" || { cat "$work/stderr"; fail "$cmd: the loss is not named"; }
  record=$(ls "$out"/*.json 2>/dev/null | head -1)
  [ -n "$record" ] || fail "$cmd: no record written"
  python3 - "$record" <<'PY' || fail "$cmd: the record is not flagged partial"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["partial"] is True and r["outcome"] == "aborted", (r["partial"], r["outcome"])
PY
  ls "$out"/*.html > /dev/null 2>&1 || fail "$cmd: no report page"
  echo "ok: $cmd"
done
