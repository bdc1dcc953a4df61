#!/usr/bin/env bash
# reconf-sim's deadline (docs/deployment.md, "Memory and time"): by default
# 5000 ms per decision, reconfd's, as --help and an evaluation's settings
# line say; --deadline-ms 0 switches it off and --iterations 0 then needs
# one; a deadline that passes before any answer still gives every step a
# configuration (the fallback, status deadline, or the answer that was in
# time), so no step goes without a decision. No verdict depends on the
# machine's speed: either status is accepted.
#
# usage: bash sim_deadline.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

echo "check: --help shows the default deadline, 5000 ms"
"$sim" --help >help.txt || fail "--help failed"
grep -A2 -- "^  --deadline-ms MS" help.txt | grep -qF "(status deadline)   [5000]" ||
  fail "--help does not show the default 5000: $(grep -A2 -- --deadline-ms help.txt)"

echo "check: the settings line says deadline_ms=5000 by default, 0 with --deadline-ms 0"
# (the standard policy: the settings line is what is checked)
# (an evaluation reports its progress on stderr)
"$sim" --runs 1 --policy standard --particles 20 --csv default.csv >/dev/null 2>default.err ||
  fail "default: $(cat default.err)"
grep -q "^# settings: .* deadline_ms=5000 " default.csv || fail "default: $(head -1 default.csv)"
"$sim" --runs 1 --policy standard --particles 20 --deadline-ms 0 --csv off.csv >/dev/null 2>off.err ||
  fail "--deadline-ms 0: $(cat off.err)"
grep -q "^# settings: .* deadline_ms=0 " off.csv || fail "--deadline-ms 0: $(head -1 off.csv)"

echo "check: --iterations 0 needs a deadline above 0"
status=0
"$sim" --policy mctsup --iterations 0 --deadline-ms 0 >out.txt 2>err.txt || status=$?
[ "$status" -eq 2 ] || fail "--iterations 0 --deadline-ms 0 exited $status"
grep -qF -- "--iterations 0 needs a --deadline-ms above 0" err.txt || fail "$(cat err.txt)"
[ "$(wc -l <err.txt)" -eq 1 ] || fail "not one line: $(cat err.txt)"

echo "check: a deadline that passes before any answer: every step still gets a configuration"
sim_ok tiny --policy mctsup --monitor none --particles 20 --iterations 0 --deadline-ms 1e-6 \
  --csv tiny.csv
[ "$(tail -n +2 tiny.csv | wc -l)" -eq 16 ] || fail "not 16 steps: $(cat tiny.csv)"
awk -F, 'NR > 1 && ($4 == "" || $4 == "none" || ($NF != "deadline" && $NF != "planned")) {
  print; exit 1 }' tiny.csv >bad_rows.txt || fail "a step without a decision: $(cat bad_rows.txt)"
grep -q ",deadline$" tiny.csv || echo "note: every step answered within 1e-6 ms on this machine"
echo "sim_deadline: all checks passed"
