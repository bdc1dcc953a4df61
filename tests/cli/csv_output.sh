#!/usr/bin/env bash
# reconf-sim --csv: the exact header, one well-formed row per mission step
# (configurations from the nine, risk a probability, quartiles ordered,
# decision time 0 for the standard policy), the same file for the same seed and
# a different one for another seed, and exit status 1 when the file cannot be
# written completely.
#
# usage: bash csv_output.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"


header='step,speed_mps,power_kw,engines,motors,risk,l1_q25,l1_q50,l1_q75,l2_q25,l2_q50,l2_q75,e1_q25,e1_q50,e1_q75,e2_q25,e2_q50,e2_q75,decision_s'
steps=16

echo "check: --csv with --policy standard writes a CSV file"
sim_ok a --particles 200 --seed 3 --policy standard --csv a.csv
[ -s a.csv ] || fail "a.csv is missing or empty"

echo "check: the header is exactly: $header"
[ "$(head -n 1 a.csv)" = "$header" ] || fail "header is: $(head -n 1 a.csv)"

echo "check: one row per step ($steps)"
rows="$(tail -n +2 a.csv | wc -l)"
[ "$rows" -eq "$steps" ] || fail "$rows data rows, expected $steps"

echo "check: every row: 19 fields, step numbers 1..$steps, engines E1/E2/E12, motors M1/M2/M12,"
echo "       numbers finite, risk in [0,1], q25 <= q50 <= q75 for l1 l2 e1 e2, decision_s 0"
tail -n +2 a.csv | awk -F, -v steps="$steps" '
  function bad(why) { printf "row %d: %s: %s\n", NR, why, $0; failed = 1; exit 1 }
  function number(x) { return x ~ /^-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/ }
  {
    if (NF != 19) bad(NF " fields, expected 19")
    if ($1 != NR) bad("step is " $1 ", expected " NR)
    if ($4 != "E1" && $4 != "E2" && $4 != "E12") bad("engines \"" $4 "\" not in {E1,E2,E12}")
    if ($5 != "M1" && $5 != "M2" && $5 != "M12") bad("motors \"" $5 "\" not in {M1,M2,M12}")
    for (i = 1; i <= NF; i++) if (i != 4 && i != 5 && !number($i)) bad("field " i " \"" $i "\" is not a finite number")
    if ($2 + 0 < 0 || $3 + 0 < 0) bad("negative speed or power")
    if ($6 + 0 < 0 || $6 + 0 > 1) bad("risk " $6 " not in [0,1]")
    for (q = 7; q <= 16; q += 3) {
      if (!($q + 0 <= $(q + 1) + 0 && $(q + 1) + 0 <= $(q + 2) + 0)) bad("quartiles in fields " q ".." q + 2 " not ordered")
      if ($q + 0 < 0) bad("negative degradation in field " q)
    }
    if ($19 + 0 != 0) bad("decision_s " $19 ", expected 0 for --policy standard")
  }
  END { if (!failed && NR != steps) { printf "%d rows, expected %d\n", NR, steps; exit 1 } }
' >rows.txt || fail "$(cat rows.txt)"

echo "check: the standard policy keeps (E12, M12) every step"
tail -n +2 a.csv | awk -F, '$4 != "E12" || $5 != "M12" { print; exit 1 }' >notstd.txt ||
  fail "row with another configuration: $(cat notstd.txt)"

echo "check: the same seed gives an identical CSV"
sim_ok b --particles 200 --seed 3 --csv b.csv
cmp -s a.csv b.csv || fail "two runs with --seed 3 differ:"$'\n'"$(diff a.csv b.csv || true)"

echo "check: a different seed gives a different CSV"
sim_ok c --particles 200 --seed 4 --csv c.csv
! cmp -s a.csv c.csv || fail "--seed 3 and --seed 4 give identical CSV files"

echo "check: the CSV does not change what goes to stdout"
sim_ok d --particles 200 --seed 3
cmp -s a.out d.out || fail "stdout with --csv differs from stdout without it"

if [ -w /dev/full ]; then
  echo "check: a CSV that cannot be written (/dev/full) gives exit status 1 and a message"
  status=0
  "$sim" --particles 20 --csv /dev/full >full.out 2>full.err || status=$?
  [ "$status" -eq 1 ] || fail "--csv /dev/full: exit status $status, expected 1; stderr: $(cat full.err)"
  grep -q 'CSV' full.err || fail "--csv /dev/full: no message about the CSV file: $(cat full.err)"
fi

echo "csv_output: all checks passed"
