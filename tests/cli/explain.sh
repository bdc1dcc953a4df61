#!/usr/bin/env bash
# reconf-sim --explain STEP prints the root's alternatives at that step's
# decision: every allowed configuration once, visits adding up to the
# iterations, exactly one chosen, the one the table applied at that step;
# bad STEP values and policies without a planner are refused with status 2.
#
# usage: bash explain.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

echo "check: the alternatives of step 12 explain the applied configuration"
# (--deadline-ms 0: the visits must add up to the whole budget, which the
# default deadline may cut short on a slow or busy machine)
sim_ok run --policy mctsup --monitor none --particles 40 --iterations 300 --deadline-ms 0 --explain 12
grep -q "^explain step 12: 9 allowed configurations, 300 iterations" run.out ||
  fail "no explanation header: $(grep explain run.out || true)"
# the rows after the column header: chosen mark (optional), name, visits, value, risk,
# success, loss, in_search
awk '/^chosen configuration/{on=1; next} on && NF>=7 {print} on && NF<7 {on=0}' run.out >alt.txt
[ "$(wc -l <alt.txt)" -eq 9 ] || fail "expected 9 alternatives: $(cat alt.txt)"
[ "$(awk '{print ($1=="*") ? $2 : $1}' alt.txt | sort -u | wc -l)" -eq 9 ] ||
  fail "an allowed configuration is missing or repeated"
visits=$(awk '{v += ($1=="*") ? $3 : $2} END {print v}' alt.txt)
[ "$visits" -eq 300 ] || fail "visits add up to $visits, not 300"
[ "$(grep -c '^ *\* ' alt.txt)" -eq 1 ] || fail "not exactly one chosen alternative"
chosen=$(awk '$1=="*" {print $2}' alt.txt)
applied=$(awk '$1 == "12" && $2 ~ /^[0-9.]+$/ {print $4}' run.out)
[ "$chosen" = "$applied" ] || fail "chosen $chosen, but step 12 applied $applied"
awk '$1=="*" && $8 != "exact" {exit 1}' alt.txt || fail "the chosen continuation is not exact"
# the plan minimises the objective's loss: no exact alternative has less
awk '$1=="*" {best=$7} $1!="*" && $7 == "exact" {alt[NR]=$6}
     END {for (k in alt) if (alt[k] < best - 1e-6) exit 1}' alt.txt ||
  fail "an exact alternative has less loss than the plan: $(cat alt.txt)"
awk '{s = ($1=="*") ? $6 : $5; if (s < 0 || s > 1) exit 1}' alt.txt ||
  fail "a success outside [0, 1]: $(cat alt.txt)"

echo "check: bad STEP values and settings exit 2 naming the problem"
for bad in 0 -1 x 1.5 "" 65 17; do
  status=0
  "$sim" --policy mctsup --iterations 10 --explain "$bad" >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "--explain '$bad' exited $status"
  grep -q -- "--explain" err.txt || fail "--explain '$bad': $(cat err.txt)"
done
for policy in standard greedy; do
  status=0
  "$sim" --policy "$policy" --explain 3 >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "--policy $policy --explain exited $status"
done
status=0
"$sim" --policy mctsup --runs 2 --csv e.csv --explain 3 >/dev/null 2>err.txt || status=$?
[ "$status" -eq 2 ] || fail "--runs with --explain exited $status"
echo "explain: all checks passed"
