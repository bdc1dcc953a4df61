#!/usr/bin/env bash
# reconf-sim --runs: one CSV row per run and policy with the promised
# columns, success exactly when the true vehicle never fell short, progress
# on stderr, shards that merge (tools/merge_eval) into the unsharded result,
# and bad evaluation flags refused with status 2.
#
# usage: bash evaluation.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
args=(--runs 6 --policy standard,greedy --particles 20 --seed 11)

echo "check: one row per run and policy, with the columns"
"$sim" "${args[@]}" --csv all.csv >all.out 2>all.err || fail "evaluation failed: $(cat all.err)"
[ "$(sed -n 3p all.csv)" = "run,seed,policy,success,first_short_step,summed_risk,decision_s_mean" ] \
  || fail "header: $(sed -n 3p all.csv)"
[ "$(tail -n +4 all.csv | wc -l)" -eq 12 ] || fail "expected 12 rows: $(cat all.csv)"
echo "check: the CSV records its settings and shard"
grep -qx "# settings: runs=6 seed=11 policies=standard+greedy monitor=pf particles=20 .* system=[0-9a-f]\{16\} particle_set=sobol" all.csv \
  || fail "no settings line: $(head -n1 all.csv)"
[ "$(sed -n 2p all.csv)" = "# shard: 1/1" ] || fail "no shard line: $(sed -n 2p all.csv)"
awk -F, 'NR > 3 {
    if ($4 != 0 && $4 != 1) exit 1
    if (($4 == 1) != ($5 == "")) exit 1
    if ($5 != "" && ($5 < 1 || $5 > 16)) exit 1
    if ($6 < 0 || $6 > 16) exit 1
    if ($2 != 10 + $1) exit 1
  }' all.csv || fail "a row breaks success/first_short_step/risk/seed rules: $(cat all.csv)"
grep -q "6/6 runs" all.err || fail "no progress on stderr: $(cat all.err)"
grep -q "95% interval" all.out || fail "no summary: $(cat all.out)"

echo "check: two shards merge into the same result"
"$sim" "${args[@]}" --shard 1/2 --csv s1.csv >/dev/null 2>s1.err || fail "shard 1/2 failed"
"$sim" "${args[@]}" --shard 2/2 --csv s2.csv >/dev/null 2>s2.err || fail "shard 2/2 failed"
for k in 1 2; do # progress names the shard and the whole count
  grep -q "^reconf-sim: shard $k/2: 3/3 runs of this shard (6 in all)," "s$k.err" ||
    fail "shard $k's progress: $(cat "s$k.err")"
done
"$src/tools/merge_eval" merged.csv s1.csv s2.csv >merged.out || fail "merge_eval failed"
cmp -s <(sort all.csv) <(sort merged.csv) || fail "merged shards differ from one run"
grep -A3 "95% interval" all.out | tail -2 >a.sum
grep -A3 "95% interval" merged.out | tail -2 >m.sum
cmp -s a.sum m.sum || fail "summaries differ: $(cat a.sum m.sum)"

echo "check: merge_eval refuses what is not exactly one evaluation"
refuses() { # WHAT PATTERN SHARD...
  local what=$1 pattern=$2 status=0
  shift 2
  "$src/tools/merge_eval" bad.csv "$@" >bad.out 2>bad.err || status=$?
  [ "$status" -eq 2 ] || fail "merge_eval $what: exit $status, expected 2"
  [ "$(wc -l <bad.err)" -eq 1 ] && grep -q "$pattern" bad.err || fail "merge_eval $what: $(cat bad.err)"
}
refuses "the same shard twice" "shard 1/2 given twice" s1.csv s1.csv s2.csv
refuses "a missing shard" "shard 2/2 is missing" s1.csv
"$sim" "${args[@]}" --particles 21 --shard 2/2 --csv other.csv >/dev/null 2>&1 || fail "shard with 21 particles failed"
refuses "other settings" "other settings than s1.csv: particles=21" s1.csv other.csv
"$sim" "${args[@]}" --shard 2/3 --csv third.csv >/dev/null 2>&1 || fail "shard 2/3 failed"
refuses "another shard count" "one of 2 shards" s1.csv third.csv
tail -n +3 s1.csv >headless.csv
refuses "a CSV without settings" "not an evaluation CSV" headless.csv s2.csv
{ cat s1.csv; sed -n 4p s2.csv; } >foreign.csv
refuses "a run of another shard" "run 2 is not in shard 1/2" foreign.csv s2.csv
{ cat s1.csv; sed -n 4p s1.csv; } >twice.csv
refuses "a row twice" "policy standard twice" twice.csv s2.csv
head -n 5 s1.csv >short.csv
refuses "missing rows" "expected 12" short.csv s2.csv

echo "check: bad evaluation flags exit 2"
for bad in "--runs 3" "--runs 0 --csv x.csv" "--policy standard,greedy" "--runs 2 --policy daemon --csv x.csv" \
           "--runs 2 --shard 3/2 --csv x.csv" "--runs 2 --policy standard,standard --csv x.csv"; do
  status=0
  # shellcheck disable=SC2086
  "$sim" $bad >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "reconf-sim $bad exited $status"
  [ -s err.txt ] || fail "reconf-sim $bad said nothing"
done
echo "evaluation: all checks passed"
