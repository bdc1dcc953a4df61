#!/usr/bin/env bash
# reconf-sim --csv: the exact header (the quartiles of every unit's state),
# one well-formed row per mission step (configurations named by units, from
# the nine, risk a probability, quartiles ordered, decision time 0 and status
# planned for the standard policy), the same file for the same seed and a
# different one for another seed, and exit status 1 when the file cannot be
# written completely.
#
# usage: bash csv_output.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

quartiles=""
for state in E1_leak_area_m2 E2_leak_area_m2 M1_eccentricity M2_eccentricity; do
  quartiles="$quartiles,${state}_q25,${state}_q50,${state}_q75"
done
header="step,speed_mps,power_kw,configuration,risk$quartiles,decision_s,status"
configurations=" E1/M1 E1/M2 E1/M1+M2 E2/M1 E2/M2 E2/M1+M2 E1+E2/M1 E1+E2/M2 E1+E2/M1+M2 "
steps=16

echo "check: --csv with --policy standard writes a CSV file"
sim_ok a --particles 200 --seed 3 --policy standard --csv a.csv
[ -s a.csv ] || fail "a.csv is missing or empty"

echo "check: the header is exactly: $header"
[ "$(head -n 1 a.csv)" = "$header" ] || fail "header is: $(head -n 1 a.csv)"

echo "check: one row per step ($steps)"
rows="$(tail -n +2 a.csv | wc -l)"
[ "$rows" -eq "$steps" ] || fail "$rows data rows, expected $steps"

echo "check: every row: 19 fields, step numbers 1..$steps, a configuration of the nine,"
echo "       numbers finite, risk in [0,1], q25 <= q50 <= q75 for every unit, decision_s 0,"
echo "       status planned"
tail -n +2 a.csv | awk -F, -v steps="$steps" -v names="$configurations" '
  function bad(why) { printf "row %d: %s: %s\n", NR, why, $0; failed = 1; exit 1 }
  function number(x) { return x ~ /^-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/ }
  {
    if (NF != 19) bad(NF " fields, expected 19")
    if ($1 != NR) bad("step is " $1 ", expected " NR)
    if (index(names, " " $4 " ") == 0) bad("configuration \"" $4 "\" not one of the nine")
    for (i = 1; i <= 18; i++) if (i != 4 && !number($i)) bad("field " i " \"" $i "\" is not a finite number")
    if ($2 + 0 < 0 || $3 + 0 < 0) bad("negative speed or power")
    if ($5 + 0 < 0 || $5 + 0 > 1) bad("risk " $5 " not in [0,1]")
    for (q = 6; q <= 15; q += 3) {
      if (!($q + 0 <= $(q + 1) + 0 && $(q + 1) + 0 <= $(q + 2) + 0)) bad("quartiles in fields " q ".." q + 2 " not ordered")
      if ($q + 0 < 0) bad("negative degradation in field " q)
    }
    if ($18 + 0 != 0) bad("decision_s " $18 ", expected 0 for --policy standard")
    if ($19 != "planned") bad("status \"" $19 "\", expected planned")
  }
  END { if (!failed && NR != steps) { printf "%d rows, expected %d\n", NR, steps; exit 1 } }
' >rows.txt || fail "$(cat rows.txt)"

echo "check: the standard policy keeps E1+E2/M1+M2 every step"
tail -n +2 a.csv | awk -F, '$4 != "E1+E2/M1+M2" { print; exit 1 }' >notstd.txt ||
  fail "row with another configuration: $(cat notstd.txt)"

echo "check: the table has the CSV's columns: each unit's state over q25 q50 q75 (and short)"
units_line="$(sed -n 2p a.out | tr -s ' ' | sed 's/^ //')"
[ "$units_line" = "E1_leak_area_m2 E2_leak_area_m2 M1_eccentricity M2_eccentricity" ] ||
  fail "table unit line is '$units_line'"
table_header="$(sed -n 3p a.out | tr -s ' ' | sed 's/^ //')"
want="step speed_mps power_kw configuration risk$(printf ' q25 q50 q75%.0s' 1 2 3 4) decision_s short status"
[ "$table_header" = "$want" ] || fail "table header is '$table_header', expected '$want'"
sed -n 4p a.out | grep -q '^   1 .* E1+E2/M1+M2 .* planned$' || fail "first table row: $(sed -n 4p a.out)"
# the state names sit over their columns: E1's over the first q50
awk 'NR == 2 { p = index($0, "E1_leak_area_m2") } NR == 3 { q = index($0, "q25") }
     END { exit !(p >= q && p <= q + 20) }' a.out || fail "E1_leak_area_m2 is not over its columns"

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
