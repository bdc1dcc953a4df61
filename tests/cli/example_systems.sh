#!/usr/bin/env bash
# The example systems with chains of their own and demand missions
# (scenarios/pumping_station.ini: one flow stage; scenarios/rover.ini: shaft
# fed by electrical): reconf-sim runs them with the standard, greedy and
# mctsup policies, with no monitor and with the particle filter, exits 0,
# prints the demand and stage0 columns of a demand mission, and gives the
# same CSV twice for the same seed (the decision times aside); the dump of
# each reads back to the same dump; and the pumping station through reconfd
# (--policy daemon, over udpm:// in a private network namespace, tools/netns)
# makes exactly the in-process planner's decisions.
#
# usage: bash example_systems.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
# --deadline-ms 0: runs are compared (the same seed twice, in-process and
# reconfd), and the default deadline binds on a slow or busy machine.
common=(--particles 20 --iterations 200 --deadline-ms 0 --seed 7)

# The CSV without its decision_s column (wall-clock time), for comparing runs.
without_times() {
  awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "decision_s") skip = i }
    { line = ""; for (i = 1; i <= NF; i++) if (i != skip) line = line (line == "" ? "" : ",") $i
      print line }' "$1"
}

for name in pumping_station rover; do
  file="$src/scenarios/$name.ini"
  echo "check: $name: --dump-scenario reads back to the same dump"
  sim_ok "$name.dump1" --scenario "$file" --dump-scenario
  grep -q '^demands = ' "$name.dump1.out" || fail "$name: the dump has no demands: $(cat "$name.dump1.out")"
  grep -q '^speeds_mps' "$name.dump1.out" && fail "$name: the dump of a demand mission has speeds"
  cp "$name.dump1.out" "$name.dumped.ini"
  sim_ok "$name.dump2" --scenario "$name.dumped.ini" --dump-scenario
  cmp -s "$name.dump1.out" "$name.dump2.out" ||
    fail "$name: the dump of the dump differs: $(diff "$name.dump1.out" "$name.dump2.out")"
  steps=$(awk '/^demands = /,/[^,]$/' "$name.dump1.out" | tr ',' '\n' | grep -c '[0-9]')
  [ "$steps" -ge 2 ] || fail "$name: $steps demands in the dump"
  for monitor in none pf; do
    for policy in standard greedy mctsup; do
      run="$name.$monitor.$policy"
      echo "check: $run"
      for again in 1 2; do
        sim_ok "$run.$again" --scenario "$file" --policy "$policy" --monitor "$monitor" \
          "${common[@]}" --csv "$run.$again.csv"
      done
      head -1 "$run.1.csv" | grep -q '^step,demand,stage0,configuration,risk,' ||
        fail "$run: CSV header: $(head -1 "$run.1.csv")"
      grep -Eq '^ *step +demand +stage0 +configuration +risk' "$run.1.out" ||
        fail "$run: no demand/stage0 header on stdout: $(head -5 "$run.1.out")"
      rows=$(($(wc -l <"$run.1.csv") - 1))
      [ "$rows" -eq "$steps" ] || fail "$run: $rows rows for $steps steps"
      # the mission's demand column is the scenario's demands, step by step
      cut -d, -f2 "$run.1.csv" | tail -n +2 | awk '{ printf "%.6g\n", $1 }' >"$run.demand"
      awk '/^demands = /,/[^,]$/' "$name.dump1.out" | sed 's/^demands = //' | tr ',' '\n' |
        awk 'NF { printf "%.6g\n", $1 }' >"$run.given"
      cmp -s "$run.demand" "$run.given" ||
        fail "$run: demand column is not the mission's: $(diff "$run.given" "$run.demand")"
      cmp -s <(without_times "$run.1.csv") <(without_times "$run.2.csv") ||
        fail "$run: the same seed gave another CSV: $(diff <(without_times "$run.1.csv") \
          <(without_times "$run.2.csv"))"
    done
  done
done

echo "check: pumping_station through reconfd in a private network namespace"
daemon_loop pumping_station --scenario "$src/scenarios/pumping_station.ini" "${common[@]}"
inproc=pumping_station.pf.mctsup.1.csv # the in-process run with the same seed and budgets
steps=$(($(wc -l <"$inproc") - 1))
planned=$(awk -F, 'NR > 1 && $NF == "planned"' pumping_station.daemon.csv | wc -l)
[ "$planned" -eq "$steps" ] ||
  fail "pumping_station: $planned of $steps steps planned by reconfd: $(cat pumping_station.daemon.csv)"
head -1 pumping_station.daemon.csv | grep -q '^step,demand,stage0,' ||
  fail "pumping_station: daemon CSV header: $(head -1 pumping_station.daemon.csv)"
same_decisions "$inproc" pumping_station.daemon.csv
echo "example_systems: all checks passed"
