#!/usr/bin/env bash
# `timerig monitor --metrics` scraped by a real Prometheus server on loopback: the monitor runs on
# the mock bench at wall-clock pace; its /metrics must pass `promtool check metrics` and hold the
# series of every family it promises with the bench's labels; Prometheus (temporary data folder,
# 1 s scrape interval) must return them through its HTTP query API, with the exchange counter
# growing between scrapes. Skipped (77) without Debian's prometheus package.
#   cli_monitor_prometheus.sh TIMERIG SOURCE_DIR
set -uo pipefail
timerig=$1
src=$2
# shellcheck source=../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"

for tool in prometheus promtool; do
  if ! command -v "$tool" >/dev/null; then
    echo "skipped: $tool not installed (Debian package prometheus)"
    exit 77
  fi
done

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
fetch() { python3 -c 'import sys, urllib.request; sys.stdout.write(urllib.request.urlopen(sys.argv[1], timeout=5).read().decode())' "$1"; }

mport=$(free_port)
started=$(date +%s.%N)
"$timerig" monitor --bench "$src/fixtures/benches/mock.yaml" --duration 20s --metrics "127.0.0.1:$mport" \
  >"$work/monitor.txt" 2>&1 &
monitor=$!
pport=$(free_port)
cat >"$work/prometheus.yml" <<YAML
global: {scrape_interval: 1s, scrape_timeout: 900ms, evaluation_interval: 1s}
scrape_configs:
  - job_name: timerig
    static_configs: [{targets: ["127.0.0.1:$mport"]}]
YAML
prometheus --config.file="$work/prometheus.yml" --storage.tsdb.path="$work/tsdb" \
  --web.listen-address="127.0.0.1:$pport" >"$work/prometheus.log" 2>&1 &
prom=$!
trap 'kill $prom $monitor 2>/dev/null; wait $prom $monitor 2>/dev/null; rm -rf "$work"' EXIT

# The monitor's own answer, once its first second is done.
for _ in $(seq 1 50); do
  fetch "http://127.0.0.1:$mport/metrics" >"$work/metrics.txt" 2>/dev/null && [ -s "$work/metrics.txt" ] && break
  sleep 0.2
done
[ -s "$work/metrics.txt" ] || fail "no /metrics from the monitor: $(cat "$work/monitor.txt")"
promtool check metrics <"$work/metrics.txt" >"$work/promtool.txt" 2>&1 ||
  fail "promtool check metrics rejects the output: $(cat "$work/promtool.txt")"
python3 - "$work/metrics.txt" <<'PY' || fail "series missing from /metrics"
import re, sys
text = open(sys.argv[1]).read()
need = {
    "timerig_frame_age_seconds": ['quantile="0.99"', 'camera_model="acme-gs-640"', 'adapter="pipeline"'],
    "timerig_frame_age_seconds_count": [], "timerig_frames_dropped_total": [],
    "timerig_adapter_staleness_seconds": ['adapter="rig-sync"'], "timerig_watchdog_alarm": ['alarm="stale"'],
    "timerig_clock_offset_seconds": [], "timerig_clock_offset_uncertainty_seconds": [],
    "timerig_clock_offset_error_bound_seconds": [],
    "timerig_clock_sync_converged": [], "timerig_clock_sync_exchanges_total": [],
    "timerig_clock_sync_rejected_exchanges_total": [],
}
for name, parts in need.items():
    lines = [l for l in text.splitlines() if re.match(name + r"[{ ]", l)]
    assert lines, name
    assert all('bench="mock-bench"' in l and 'rig_serial="SIM-RIG-0001"' in l for l in lines), (name, lines)
    for p in parts:
        assert any(p in l for l in lines), (name, p)
offset = [float(l.split()[-1]) for l in text.splitlines() if l.startswith("timerig_clock_offset_seconds{")][0]
assert 12.0 < offset < 12.6, offset  # the sim rig runs 12.5 s ahead, drifting 23 ppm
value = lambda name: [float(l.split()[-1]) for l in text.splitlines() if l.startswith(name + "{")][0]
sigma, bound = value("timerig_clock_offset_uncertainty_seconds"), value("timerig_clock_offset_error_bound_seconds")
assert 0 < sigma < 1e-3 and 0 < bound < 0.05, (sigma, bound)
PY

# Prometheus's view: the series through its query API, the counter growing between scrapes.
query() { fetch "http://127.0.0.1:$pport/api/v1/query?query=$1"; }
value_of() { python3 -c 'import json, sys; r = json.load(sys.stdin)["data"]["result"]; print(r[0]["value"][1] if r else "")'; }
first=""
for _ in $(seq 1 60); do
  first=$(query timerig_clock_sync_exchanges_total 2>/dev/null | value_of 2>/dev/null)
  [ -n "$first" ] && break
  sleep 0.5
done
[ -n "$first" ] || fail "Prometheus never returned timerig_clock_sync_exchanges_total: $(tail -5 "$work/prometheus.log")"
query 'timerig_frame_age_seconds%7Bquantile%3D%220.99%22%7D' >"$work/age.json" || fail "query failed"
python3 - "$work/age.json" <<'PY' || fail "Prometheus lacks the frame-age series or its labels"
import json, sys
r = json.load(open(sys.argv[1]))["data"]["result"]
assert r, "no frame age series"
m = r[0]["metric"]
assert m["camera_model"] == "acme-gs-640" and m["bench"] == "mock-bench" and m["adapter"] == "pipeline", m
assert 0.001 < float(r[0]["value"][1]) < 0.05, r[0]["value"]
PY
later=""
for _ in $(seq 1 20); do
  sleep 1
  later=$(query timerig_clock_sync_exchanges_total | value_of)
  python3 -c 'import sys; sys.exit(0 if float(sys.argv[2]) > float(sys.argv[1]) else 1)' "$first" "$later" && break
done
python3 -c 'import sys; sys.exit(0 if float(sys.argv[2]) > float(sys.argv[1]) else 1)' "$first" "$later" ||
  fail "the exchange counter did not grow between scrapes ($first, then $later): the monitor is not live"
wait $monitor
code=$?
[ $code -eq 0 ] || fail "monitor exited $code: $(tail -5 "$work/monitor.txt")"
# Its 20 simulated seconds took 20 s of wall clock (unpaced, the simulated bench is done in well under 1 s).
python3 -c 'import sys, time; sys.exit(0 if time.time() - float(sys.argv[1]) >= 19.5 else 1)' "$started" ||
  fail "the monitor did not keep to wall-clock time: 20 s of monitoring ended early"
echo "cli monitor prometheus ok (exchanges $first -> $later)"
