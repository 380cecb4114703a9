#!/usr/bin/env bash
# Ctrl-C during `timerig sync` on the rig firmware under QEMU (fixtures/benches/qemu.yaml): the run
# ends at its next second, writes a partial record whose reason is `interrupted` and its report,
# says so on stderr, exits 130, and leaves no QEMU behind. Skipped (77) without the firmware image.
#   cli_sync_interrupted.sh TIMERIG SOURCE_DIR FIRMWARE
set -uo pipefail
timerig=$1
src=$2
firmware=$3
# shellcheck source=../../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"
qemu_bench "$firmware"

"$timerig" sync --bench "$work/qemu.yaml" --duration 600s --out "$work/out" >"$work/stdout" 2>"$work/stderr" &
pid=$!
# Some seconds of exchanges first (one status line a second), then Ctrl-C.
for _ in $(seq 1 100); do
  [ "$(grep -c '^t=' "$work/stdout" 2>/dev/null || echo 0)" -ge 4 ] && break
  sleep 0.2
done
kill -INT "$pid"
wait "$pid"
rc=$?
cat "$work/stdout" "$work/stderr"
[ $rc -eq 130 ] || fail "sync interrupted exited $rc, expected 130"
lines=$(grep -c '^t=' "$work/stdout")
[ "$lines" -ge 4 ] && [ "$lines" -lt 60 ] || fail "expected the seconds before the interrupt, got $lines"
grep -q "partial: interrupted" "$work/stderr" || fail "stderr must say the record is partial: interrupted"
record=$(ls "$work"/out/*.json)
[ -n "$record" ] || fail "no record"
python3 - "$record" <<'PY' || fail "record"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["partial"] is True and r["outcome"] == "aborted", r["outcome"]
assert "partial: interrupted" in r["notes"], r["notes"]
assert r["procedure"]["name"] == "clock_sync"
PY
python3 "$src/tests/support/validate_records.py" "$src/fixtures/schema/record.schema.json" "$record" || fail "schema"
[ -s "${record%.json}.html" ] || fail "no report beside the record"
sleep 0.5
if pgrep -u "$(id -u)" -f -- "qemu-system-arm.*$firmware" >/dev/null 2>&1; then
  fail "QEMU still runs after the interrupted sync"
fi
echo "cli sync interrupted ok"
