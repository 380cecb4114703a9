#!/usr/bin/env bash
# with_postgres.sh SOURCE_DIR STATE_DIR COMMAND...: runs COMMAND with TIMERIG_BENCH_PG_URL naming a
# throw-away PostgreSQL server on loopback (the store tests' fixture), stopped afterwards. Without
# the server binaries COMMAND runs without the variable, and says what it skipped.
set -uo pipefail
src=$1
state=$2
shift 2
fixture="$src/tests/calibration/postgres_fixture.sh"
bash "$fixture" start "$state" >/dev/null || exit 1
trap 'bash "$fixture" stop "$state"' EXIT
if [ -f "$state/url" ]; then
  TIMERIG_BENCH_PG_URL=$(cat "$state/url") "$@"
else
  echo "PostgreSQL: $(cat "$state/skip")"
  "$@"
fi
