#!/usr/bin/env bash
# The README's quick start. Sets everything up on a fresh Debian 12 machine (packages, configure,
# build), then runs one job:
#   scripts/quickstart.sh demo [timerig demo flags...]   a complete mocked bench session
#   scripts/quickstart.sh test [ctest flags...]          the whole test suite
# Environment: BUILD_DIR (default build), CMAKE_ARGS (extra configure flags), JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."

job=${1:-}
shift || true
case "$job" in
  demo | test) ;;
  *)
    echo "usage: $0 demo|test [args...]" >&2
    exit 2
    ;;
esac

bash scripts/install-deps.sh
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja ${CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$jobs"

if [ "$job" = demo ]; then
  exec "$build_dir/timerig" demo "$@"
fi
cd "$build_dir"
exec ctest --output-on-failure -j "$jobs" "$@"
