#!/usr/bin/env bash
# The `timerig` front: it hands `db` to timerig-db, which loads no device stack, and every other
# command to timerig-bench, by exec (same output, same exit code); it says so when one is missing,
# and passes file capabilities (setcap) on as ambient ones.
#   cli_front.sh TIMERIG TIMERIG_BENCH SOURCE_DIR
set -uo pipefail
timerig=$1
bench_cli=$2
src=$3
# shellcheck source=../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"

# A store query maps no camera, USB or OpenCV library (the loader lists what it maps).
LD_DEBUG=libs "$timerig" db units --db "sqlite://$work/store.sqlite" >"$work/units.txt" 2>"$work/libs.txt" ||
  fail "db units on an empty store: $(cat "$work/units.txt")"
grep -q "calling init:" "$work/libs.txt" || fail "LD_DEBUG=libs said nothing: the check would not see a library"
loaded=$(grep -oE "(libcamera|libaravis|libopencv_core|libusb-1.0|libhidapi|libgpiod)[^ /]*\.so" "$work/libs.txt" |
  sort -u)
[ -z "$loaded" ] || fail "db units loaded device libraries: $loaded"
# ... which the bench commands do.
LD_DEBUG=libs "$timerig" --version >/dev/null 2>"$work/libs_bench.txt" || fail "--version"
grep -q "libcamera" "$work/libs_bench.txt" || fail "timerig --version did not run timerig-bench"

# Every other command is timerig-bench's: output and exit codes pass through.
[ "$("$timerig" --version)" = "$("$bench_cli" --version)" ] || fail "--version differs from timerig-bench's"
"$timerig" --help >"$work/help.txt" || fail "--help"
for sub in demo sync pps commission db; do
  grep -qE "^ +$sub " "$work/help.txt" || fail "--help does not list $sub: $(cat "$work/help.txt")"
done
"$timerig" -q validate --bench "$work/missing.yaml" >/dev/null 2>&1
[ $? -eq 2 ] || fail "validate of a missing bench file: expected exit 2"
"$timerig" db frobnicate >/dev/null 2>&1
[ $? -eq 2 ] || fail "an unknown db subcommand: expected exit 2"
"$timerig" -v db units --db "sqlite://$work/store.sqlite" >/dev/null || fail "a global flag before db"

# Without timerig-bench beside it, the front says what is missing.
mkdir "$work/alone"
cp "$timerig" "$work/alone/timerig"
for pair in "sync timerig-bench" "db timerig-db"; do
  set -- $pair
  "$work/alone/timerig" "$1" --bench x.yaml >"$work/alone.txt" 2>&1
  code=$?
  [ $code -eq 127 ] || fail "$1 without $2: expected exit 127, got $code"
  grep -q "cannot run $work/alone/$2" "$work/alone.txt" || fail "the message: $(cat "$work/alone.txt")"
done

# `setcap cap_sys_time+ep timerig` (PPS capture) reaches timerig-bench: here a script in its place
# that prints its ambient set, run as an unprivileged user (root keeps its capabilities anyway).
if [ "$(id -u)" -ne 0 ] || ! command -v setcap >/dev/null || ! command -v setpriv >/dev/null; then
  echo "capabilities: skipped (needs root to setcap, setcap and setpriv)"
else
  mkdir "$work/caps"
  chmod 755 "$work" "$work/caps"
  cp "$timerig" "$work/caps/timerig"
  printf '#!/bin/sh\ngrep CapAmb /proc/self/status\n' >"$work/caps/timerig-bench"
  chmod 755 "$work/caps/timerig" "$work/caps/timerig-bench"
  if ! setcap cap_sys_time+ep "$work/caps/timerig" 2>"$work/setcap.txt"; then
    echo "capabilities: skipped (this file system takes no file capabilities: $(cat "$work/setcap.txt"))"
  else
    amb=$(setpriv --reuid=65534 --regid=65534 --clear-groups "$work/caps/timerig" sync | awk '{print $2}')
    # CAP_SYS_TIME is bit 25.
    [ "$amb" = "0000000002000000" ] || fail "ambient capabilities after the exec: got '$amb', expected CAP_SYS_TIME"
    amb=$(setpriv --reuid=65534 --regid=65534 --clear-groups "$work/caps/timerig-bench" | awk '{print $2}')
    [ "$amb" = "0000000000000000" ] || fail "the script alone already has ambient capabilities: $amb"
  fi
fi
echo "cli front ok"
