#!/usr/bin/env bash
# `timerig budget` end to end: the shipped UAV budget closes (exit 0) and prints the sum-of-p99s
# comparison; a tighter freshness budget exits 1; --json carries the budget's keys; the baseline gate
# fails a widened p99; a malformed file exits 2 naming file:line:key.
#   cli_budget.sh TIMERIG SOURCE_DIR
set -uo pipefail
timerig=$1
src=$2
# shellcheck source=../support/cli_prelude.sh
source "$src/tests/support/cli_prelude.sh"

out=$("$timerig" budget "$src/fixtures/budgets/uav-obstacle-avoidance.yaml" --out "$work/a") || fail "UAV budget should close"
echo "$out"
grep -q "sum of p99s" <<<"$out" || fail "no sum-of-p99s line"
grep -q "dominant" <<<"$out" || fail "no dominant stage"
ls "$work"/a/budget-*.html >/dev/null || fail "no HTML report beside the budget record"

json=$("$timerig" budget "$src/fixtures/budgets/uav-obstacle-avoidance.yaml" --json --out "$work/b") || fail "--json run"
python3 - "$json" <<'PY' || fail "--json keys"
import json, sys
j = json.loads(sys.argv[1])
for k in ("p50_ms", "p99_ms", "p999_ms", "sum_of_p99_ms", "dominant_stage", "standoff_m", "closes"):
    assert k in j, k
assert j["p99_ms"] < j["sum_of_p99_ms"], j
assert j["closes"] is True
PY

sed 's/^freshness_budget_ms: .*/freshness_budget_ms: 400/' "$src/fixtures/budgets/uav-obstacle-avoidance.yaml" >"$work/tight.yaml"
"$timerig" budget "$work/tight.yaml" --out "$work/c" >/dev/null
[ $? -eq 1 ] || fail "a budget that does not close must exit 1"

baseline=$(ls "$work"/a/budget-*.json)
sed 's/median_ms: 150, sigma: 0.30/median_ms: 150, sigma: 0.40/' "$src/fixtures/budgets/uav-obstacle-avoidance.yaml" >"$work/wider.yaml"
"$timerig" budget "$work/wider.yaml" --baseline "$baseline" --tolerance 2 --out "$work/d" >"$work/d.txt"
[ $? -eq 1 ] || fail "a p99 widened beyond the tolerance must exit 1"
grep -q "FAIL" "$work/d.txt" || fail "the baseline line should say FAIL"
"$timerig" budget "$src/fixtures/budgets/uav-obstacle-avoidance.yaml" --baseline "$baseline" --tolerance 2 --out "$work/e" >/dev/null ||
  fail "the same budget against its own baseline must pass"

printf 'budget: x\nspeed_m_s: 1\nfreshness_budget_ms: 5\nstages:\n  - {name: a, dist: lognormal, median_ms: 2, sigma: 9}\n' >"$work/bad.yaml"
err=$("$timerig" budget "$work/bad.yaml" --out "$work/f" 2>&1)
[ $? -eq 2 ] || fail "a malformed budget must exit 2"
grep -q "bad.yaml:5:.*stages\[0\].sigma" <<<"$err" || fail "error should name file:line:key, got: $err"
echo "cli budget ok"
