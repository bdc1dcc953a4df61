#!/usr/bin/env bash
# Sea states (docs/demand.md, "Sea states"): a scenario with weighted sea
# states runs with either --demand-model, reproducibly; the true vehicle
# keeps one state (one speed factor) for the whole mission, the same whatever
# the planner assumes, and through a --mission-update; --dump-scenario
# writes the keys and reads back;
# reconfd, sent the states by --policy daemon over udpm:// in a private
# network namespace (tools/netns), decides as the in-process planner; bad
# values exit 2 naming the key.
#
# usage: bash sea_states.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

# The CSV without its decision_s column (wall-clock time).
untimed() { awk -F, '{ NF = NF - 2; print }' OFS=, "$1"; }

printf '[mission]\nsea_state_weights = 1, 1\nsea_state_speed_factors = 1, 1.1\n' >sea.ini

echo "check: both demand models run a sea-state scenario, reproducibly"
# (--deadline-ms 0 here and in the loop below: runs are compared, and the
# default deadline binds on a slow or busy machine, docs/deployment.md)
for model in distribution mean; do
  for run in a b; do
    sim_ok "$model-$run" --scenario sea.ini --policy mctsup --iterations 100 --deadline-ms 0 --particles 30 \
      --demand-model "$model" --seed 4 --csv "$model-$run.csv" $(small_or "" "--improve-kicks 0")
  done
  cmp -s <(untimed "$model-a.csv") <(untimed "$model-b.csv") || fail "$model: not reproducible"
done
cmp -s <(cut -d, -f2 distribution-a.csv) <(cut -d, -f2 mean-a.csv) || fail "true speeds differ"

echo "check: the true vehicle keeps one sea state for its mission, and both states occur"
sim_ok ref --policy standard --csv ref.csv
factors=""
for seed in 1 2 3 4 5 6 7 8; do
  sim_ok "standard-$seed" --scenario sea.ini --policy standard --seed "$seed" --csv "s$seed.csv"
  f="$(paste -d, <(grep -v '^#' ref.csv | cut -d, -f2) <(grep -v '^#' "s$seed.csv" | cut -d, -f2) |
    awk -F, 'NR > 1 { r = sprintf("%.3f", $2 / $1); if (seen != "" && r != seen) bad = 1; seen = r }
             END { if (bad) print "mixed"; else print seen }')"
  [ "$f" = "1.000" ] || [ "$f" = "1.100" ] || fail "seed $seed: speed factors $f (want 1 or 1.1 throughout)"
  factors="$factors $f"
done
case "$factors" in *1.000*) ;; *) fail "no calm mission in 8:$factors" ;; esac
case "$factors" in *1.100*) ;; *) fail "no rough mission in 8:$factors" ;; esac

echo "check: a --mission-update keeps the sea state"
rough="$(echo $factors | tr ' ' '\n' | grep -n '^1.100$' | head -1 | cut -d: -f1)"
sim_ok update --scenario sea.ini --policy standard --seed "$rough" \
  --mission-update 9:5,5,5,5,5,5,5,5 --csv update.csv
speeds="$(grep -v '^#' update.csv | awk -F, 'NR > 9 { printf "%s ", $2 }')"
[ "$speeds" = "5.5 5.5 5.5 5.5 5.5 5.5 5.5 5.5 " ] || fail "updated steps' true speeds: $speeds"

echo "check: --dump-scenario writes the sea states, and the dump reads back the same"
sim_ok dump --scenario sea.ini --dump-scenario
grep -qx 'sea_state_weights = 1, 1' dump.out || fail "no weights in the dump"
grep -qx 'sea_state_speed_factors = 1, 1.1' dump.out || fail "no factors in the dump"
cp dump.out dumped.ini
sim_ok again --scenario dumped.ini --dump-scenario
cmp -s dump.out again.out || fail "the dump does not read back the same"

echo "check: reconfd, sent the sea states by --policy daemon, decides as in-process"
# (under the sanitizers and qemu, RECONF_TEST_SMALL, without the local search's restarts, on both sides:
# tests/cli/daemon_scenarios.sh says why)
loop=(--scenario sea.ini --particles 30 --iterations 150 --deadline-ms 0 --seed 3 $(small_or "" "--improve-kicks 0"))
sim_ok inproc "${loop[@]}" --policy mctsup --csv inproc.csv
daemon_loop loop "${loop[@]}"
same_decisions inproc.csv loop.daemon.csv

echo "check: bad sea states exit 2 naming the key"
expect_bad() {
  local what="$1" needle="$2" text="$3"
  printf '[mission]\n%b' "$text" >bad.ini
  local status=0
  "$sim" --scenario bad.ini >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "$what exited $status"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "$what: not one line: $(cat err.txt)"
  grep -q -- "$needle" err.txt || fail "$what: $(cat err.txt)"
}
expect_bad "factor 0" "sea_state_speed_factors" \
  'sea_state_weights = 1\nsea_state_speed_factors = 0\n'
expect_bad "factor above 3" "sea_state_speed_factors" \
  'sea_state_weights = 1\nsea_state_speed_factors = 3.5\n'
expect_bad "weight 0" "sea_state_weights" 'sea_state_weights = 0\nsea_state_speed_factors = 1\n'
expect_bad "text weight" "sea_state_weights" 'sea_state_weights = calm\n'
expect_bad "counts differ" "sea_state_speed_factors" \
  'sea_state_weights = 1, 1\nsea_state_speed_factors = 1\n'
expect_bad "nine states" "sea_state_weights" 'sea_state_weights = 1, 1, 1, 1, 1, 1, 1, 1, 1\n'
expect_bad "unknown key" "sea_state_weight" 'sea_state_weight = 1\n'
echo "sea_states: all checks passed"
