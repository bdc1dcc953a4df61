#!/usr/bin/env bash
# A mission step that no allowed configuration can meet is not an error:
# reconf-sim plans it with risk 1 and says which step and why.
#
# usage: bash unmeetable_mission.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

printf '[mission]\nspeeds_mps = 4.4, 8.0, 4.2\n' >fast.ini
for policy in standard greedy mctsup; do
  echo "check: --policy $policy on a mission whose step 2 asks more than both motors can give"
  sim_ok "$policy" --scenario fast.ini --policy "$policy" --monitor none --particles 30 \
    --iterations 300 --csv "$policy.csv"
  grep -q '^step 2: no allowed configuration can deliver 135.77 kW' "$policy.out" \
    || fail "$policy: no note about step 2: $(cat "$policy.out")"
  [ "$(grep -c 'no allowed configuration can deliver' "$policy.out")" -eq 1 ] \
    || fail "$policy: a note for a step that can be met: $(cat "$policy.out")"
  awk -F, 'NR == 3 && $5 != 1 { exit 1 }' "$policy.csv" || fail "$policy: step 2 risk is not 1"
done
echo "unmeetable_mission: all checks passed"
