#!/usr/bin/env bash
# The planner's objectives from the command line (docs/planner.md,
# "Objectives"): reconf-sim takes every name of --objective and records it in
# an evaluation's settings line; reconfd takes it as a flag and as the config
# key objective, and refuses another name with exit 2 and one line. About 10 s.
#
# usage: bash objectives.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"
names="summed-risk mission-success time-to-shortfall success-then-time success-then-steps"

grep -qF -- "--objective NAME   what the search maximises: ${names// /, }   [success-then-steps]" \
  <("$sim" --help) || fail "reconf-sim --help does not list the objectives and the default"
for o in $names; do
  echo "check: reconf-sim --objective $o"
  # (under the sanitizers and qemu, RECONF_TEST_SMALL, one run of a smaller budget without restarts: the
  # settings line is what is checked)
  "$sim" --policy mctsup --runs "$(small_or 2 1)" --monitor none --particles 20 \
    --iterations "$(small_or 200 50)" $(small_or "" "--improve-kicks 0") \
    --objective "$o" --csv "$o.csv" >"$o.out" 2>"$o.err" || fail "$o: exited $?: $(cat "$o.err")"
  grep -q "^# settings: .* objective=$o " "$o.csv" || fail "$o: not in the settings line: $(head -1 "$o.csv")"
done

expect_status2() { # NEEDLE ARG...: reconfd exits 2 with one line on stderr holding NEEDLE
  local needle="$1"
  shift
  local status=0
  "$daemon" "$@" >out.txt 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "reconfd $* exited $status, not 2"
  grep -qF -- "$needle" err.txt || fail "reconfd $*: stderr lacks '$needle': $(cat err.txt)"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "reconfd $*: not one line on stderr: $(cat err.txt)"
}

echo "check: reconfd --help lists --objective with the names"
"$daemon" --help >help.txt || fail "reconfd --help failed"
grep -qF -- "--objective NAME" help.txt || fail "reconfd --help lacks --objective"
grep -qF -- "${names// /, }" help.txt || fail "reconfd --help lacks the objective names"

echo "check: reconfd refuses an unknown objective, as a flag and in a file"
expect_status2 "--objective 'lexicographic'" --objective lexicographic
printf '[reconfd]\nobjective = best\n' >bad.ini
expect_status2 "bad.ini: [reconfd] objective = 'best'" --config bad.ini

for o in $names; do
  echo "check: reconfd runs with objective = $o from its config file"
  printf '[reconfd]\nlcm_url = memq://\niterations = 50\nobjective = %s\n' "$o" >"$o.ini"
  "$daemon" --config "$o.ini" --run-seconds 0.2 >"$o.dout" 2>"$o.derr" \
    || fail "reconfd with objective = $o failed: $(cat "$o.derr")"
done
echo "objectives: all checks passed"
