#!/usr/bin/env bash
# A throw-away PostgreSQL 15 on loopback for the store tests (a ctest fixture).
#   postgres_fixture.sh start STATE_DIR   initdb in a temporary folder, start on a free port, write
#                                         STATE_DIR/url; without the server binaries write
#                                         STATE_DIR/skip with the reason (the tests then exit 77)
#   postgres_fixture.sh stop STATE_DIR    stop the server and remove its folder
# postgres refuses to run as root, so under root (CI) the server runs as the postgres user.
set -euo pipefail
action=${1:?start|stop}
state=${2:?state directory}
bindir=${PG_BINDIR:-/usr/lib/postgresql/15/bin}

as_server=()
if [ "$(id -u)" -eq 0 ]; then
  as_server=(runuser -u postgres --)
fi

case "$action" in
  start)
    rm -rf "$state"
    mkdir -p "$state"
    for tool in initdb pg_ctl postgres; do
      if [ ! -x "$bindir/$tool" ]; then
        echo "PostgreSQL 15 server binaries not found ($bindir/$tool missing; Debian package postgresql-15)" >"$state/skip"
        echo "skip: $(cat "$state/skip")"
        exit 0
      fi
    done
    data=$(mktemp -d "${TMPDIR:-/tmp}/timerig-pg.XXXXXX")
    echo "$data" >"$state/datadir"
    if [ "$(id -u)" -eq 0 ]; then
      chown postgres: "$data"
    fi
    "${as_server[@]}" "$bindir/initdb" -D "$data/db" -U postgres -A trust -E UTF8 --no-sync >"$state/initdb.log" 2>&1 ||
      { cat "$state/initdb.log"; exit 1; }
    # A free port: ask the kernel for one, then retry if another process took it meanwhile.
    for attempt in 1 2 3 4 5; do
      port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
      if "${as_server[@]}" "$bindir/pg_ctl" -D "$data/db" -l "$data/server.log" -w -t 60 \
        -o "-c listen_addresses=127.0.0.1 -p $port -k $data -c fsync=off -c max_connections=50" start >"$state/pg_ctl.log" 2>&1; then
        echo "postgresql://postgres@127.0.0.1:$port/postgres" >"$state/url"
        echo "PostgreSQL started on 127.0.0.1:$port (data in $data)"
        exit 0
      fi
      echo "start attempt $attempt on port $port failed" >&2
      cat "$data/server.log" >&2 || true
    done
    exit 1
    ;;
  stop)
    if [ -f "$state/datadir" ]; then
      data=$(cat "$state/datadir")
      "${as_server[@]}" "$bindir/pg_ctl" -D "$data/db" -m fast -w stop >/dev/null 2>&1 || true
      rm -rf "$data"
    fi
    rm -f "$state/url" "$state/datadir"
    ;;
  *)
    echo "usage: $0 start|stop STATE_DIR" >&2
    exit 2
    ;;
esac
