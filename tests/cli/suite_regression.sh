#!/usr/bin/env bash
# Plan quality on a fixed subset of the suite (docs/suite.md): the defaults
# at 10,000 iterations must stay within the regret limits below on problems
# where the earlier defaults or the greedy baseline fall short, the judge
# must reproduce proven references, the check itself must be able to fail,
# and bad suite files are refused with status 2.
#
# usage: bash suite_regression.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
bin="$(dirname "$sim")"
bench="$bin/reconf-bench"
reference="$bin/reconf-reference"
suite="$src/scenarios/suite"

# Short problems of five systems; on p08, p11 and p23 the defaults before
# the suite had regrets of 0.09, 0.83 and 0.19, greedy 0.06, 0.04, 0.31; on
# p17 the defaults without the floor of restarts (improve_min_kicks) 0.03.
subset=p02,p05,p08,p11,p14,p17,p19,p23
# The limits: the issue's targets (mean 0.005, worst 0.02 of summed risk).
max_mean=0.005
max_worst=0.02

echo "check: the defaults stay within mean $max_mean and worst $max_worst on $subset"
"$bench" --suite "$suite" --problems "$subset" --methods defaults --budgets 10k \
  --check-mean "$max_mean" --check-worst "$max_worst" >defaults.out 2>defaults.err ||
  fail "regression: $(cat defaults.err) $(cat defaults.out)"
rows=$(grep -c '^p[0-9][0-9]-' defaults.out)
[ "$rows" -eq 8 ] || fail "expected 8 problem rows, got $rows: $(cat defaults.out)"
grep -q '^defaults   10k ' defaults.out || fail "no summary row: $(cat defaults.out)"

echo "check: the check fails where the regret is above its limit (greedy on p11)"
status=0
"$bench" --suite "$suite" --problems p11 --methods greedy --check-method greedy \
  --check-worst 0.01 >greedy.out 2>greedy.err || status=$?
[ "$status" -eq 1 ] || fail "greedy's regret passed a 0.01 limit (status $status): $(cat greedy.out)"
grep -q 'greedy at -: mean regret' greedy.err || fail "message: $(cat greedy.err)"

echo "check: the judge and the branch and bound reproduce proven references"
for p in p02-small_engines-random-8 p19-reference-rising-9; do
  want=$(grep "^$p," "$suite/references.csv" | cut -d, -f3,5)
  [ "${want#*,}" = 1 ] || fail "$p is not proven in references.csv"
  got=$("$reference" --suite "$suite" --problem "$p" --beam 8 --bnb-seconds 600 \
          --local-seconds 5 2>/dev/null | tail -1 | cut -d, -f3,5)
  [ "$got" = "$want" ] || fail "$p: reconf-reference gives $got, references.csv $want"
done

echo "check: bad suite files are refused with status 2 and a reason"
mkdir bad
cp "$suite"/p02-*.ini "$suite/index.csv" bad/
for case in header field plan; do
  case $case in
    header) printf 'problem,value\n' >bad/references.csv ;;
    field) { head -1 "$suite/references.csv"; sed 's/,0.720000,/,-1,/' <(grep '^p02' "$suite/references.csv"); } >bad/references.csv ;;
    plan) { head -1 "$suite/references.csv"; grep '^p02' "$suite/references.csv" | sed 's#,E1+E2/M1+M2 #,E9/M1 #'; } >bad/references.csv ;;
  esac
  status=0
  "$bench" --suite bad --problems p02 --methods standard >bad.out 2>bad.err || status=$?
  [ "$status" -eq 2 ] || fail "$case: status $status, expected 2: $(cat bad.err)"
  grep -q 'references.csv' bad.err || fail "$case: the message names no file: $(cat bad.err)"
done
status=0
"$bench" --suite "$suite" --methods nonsense >bad.out 2>bad.err || status=$?
[ "$status" -eq 2 ] && grep -q "unknown method 'nonsense'" bad.err || fail "unknown method: $(cat bad.err)"
echo "ok"
