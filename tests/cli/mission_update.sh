#!/usr/bin/env bash
# reconf-sim --mission-update STEP:SPEEDS replaces the speeds from STEP on
# (the rows before are those of the unchanged run) and malformed updates are
# refused with status 2.
#
# usage: bash mission_update.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

echo "check: speeds change from the update's step on, not before"
sim_ok base --policy standard --particles 50 --csv base.csv
"$sim" --policy standard --particles 50 --mission-update 14:4.2,4.2,4.2 --csv upd.csv \
  >upd.out 2>upd.err || fail "update run failed: $(cat upd.err)"
grep -q "mission update: from step 14 on, 3 new speeds" upd.out || fail "no update line"
head -n 14 base.csv >base.head
head -n 14 upd.csv >upd.head
cmp -s base.head upd.head || fail "rows before step 14 differ"
for step in 14 15 16; do
  grep -q "^$step,4.2," upd.csv || fail "step $step is not at 4.2 m/s"
done

echo "check: malformed updates exit 2 naming the flag"
for bad in "14" "0:4.2" "17:4.2" "14:4.2,4.2" "14:4.2,x,4.2" "14:4.2,nan,4.2" "14:-1,4.2,4.2" "x:4.2"; do
  status=0
  "$sim" --mission-update "$bad" >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "--mission-update '$bad' exited $status"
  grep -q -- "--mission-update" err.txt || fail "--mission-update '$bad': $(cat err.txt)"
done
echo "mission_update: all checks passed"
