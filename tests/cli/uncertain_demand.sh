#!/usr/bin/env bash
# Uncertain demand (docs/demand.md): a scenario whose speeds have standard
# deviation 0 plans and runs exactly as the reference does; with a standard
# deviation the true vehicle's speed is its own draw, reproducible from the
# seed, with either --demand-model, and reconfd (over udpm:// in a private
# network namespace, tools/netns) decides as the in-process planner; bad
# values exit 2 naming the key or flag.
#
# usage: bash uncertain_demand.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

# The CSV without its decision_s column (wall-clock time).
untimed() { awk -F, '{ NF = NF - 2; print }' OFS=, "$1"; }

echo "check: sd 0 given explicitly plans exactly as the reference"
# (--deadline-ms 0 in every run compared here: the default deadline binds on a
# slow or busy machine, docs/deployment.md)
printf '[mission]\nspeeds_sd_mps = 0\n' >zero.ini
sim_ok ref --policy mctsup --iterations 200 --deadline-ms 0 --particles 40 --csv ref.csv
sim_ok zero --scenario zero.ini --policy mctsup --iterations 200 --deadline-ms 0 --particles 40 --csv zero.csv
cmp -s <(untimed ref.csv) <(untimed zero.csv) || fail "sd 0 changed the plan or the states"

echo "check: with sd the true vehicle draws its own speeds, the same for the same seed"
printf '[mission]\nspeed_sd_fraction = 0.1\n' >sd.ini
for model in distribution mean; do
  sim_ok "$model-a" --scenario sd.ini --policy mctsup --iterations 100 --deadline-ms 0 --particles 30 \
    --demand-model "$model" --csv "$model-a.csv" $(small_or "" "--improve-kicks 0")
  sim_ok "$model-b" --scenario sd.ini --policy mctsup --iterations 100 --deadline-ms 0 --particles 30 \
    --demand-model "$model" --csv "$model-b.csv" $(small_or "" "--improve-kicks 0")
  cmp -s <(untimed "$model-a.csv") <(untimed "$model-b.csv") || fail "$model: not reproducible"
done
# the same true speeds whatever the planner assumes (the truth stream is its own)
cmp -s <(cut -d, -f2 distribution-a.csv) <(cut -d, -f2 mean-a.csv) || fail "true speeds differ"
cut -d, -f2 ref.csv >mean_speeds
cut -d, -f2 distribution-a.csv >drawn_speeds
! cmp -s mean_speeds drawn_speeds || fail "the true vehicle kept the mean speeds"

echo "check: reconfd, sent the distribution by --policy daemon, decides as in-process"
# (under the sanitizers and qemu, RECONF_TEST_SMALL, without the local search's restarts, on both sides:
# tests/cli/daemon_scenarios.sh says why)
loop=(--scenario sd.ini --particles 30 --iterations 150 --deadline-ms 0 --seed 3 $(small_or "" "--improve-kicks 0"))
sim_ok inproc "${loop[@]}" --policy mctsup --csv inproc.csv
daemon_loop loop "${loop[@]}"
same_decisions inproc.csv loop.daemon.csv

echo "check: bad demand settings exit 2 naming the key or flag"
expect_bad() {
  local what="$1" needle="$2"
  shift 2
  local status=0
  "$sim" "$@" >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "$what exited $status"
  grep -q -- "$needle" err.txt || fail "$what: $(cat err.txt)"
}
expect_bad "--demand-model bogus" "--demand-model" --demand-model bogus
printf '[mission]\nspeeds_sd_mps = 0.1, 0.2\n' >len.ini
expect_bad "sd list of 2 for 16 steps" "speeds_sd_mps" --scenario len.ini
printf '[mission]\nspeeds_sd_mps = -1\n' >neg.ini
expect_bad "negative sd" "speeds_sd_mps" --scenario neg.ini
printf '[mission]\nspeeds_sd_mps = 0.1\nspeed_sd_fraction = 0.1\n' >both.ini
expect_bad "sd list and fraction" "speed_sd_fraction" --scenario both.ini
echo "uncertain_demand: all checks passed"
